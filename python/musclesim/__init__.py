"""musclesim: Hill-type musculoskeletal simulation (Thelen 2003) on any URDF tree.

The package binds the Rust library musclesim (no second implementation): files are read and
compiled into an immutable :class:`Model`, simulated, run through protocol files, checked with
positioned diagnostics, and the paper's tables are reproduced, with the command line's
guarantees. All angles and positions are SI (radians, metres); vectors are 1-D numpy arrays in
``Model.coordinates`` order, or dicts by coordinate name.

>>> import musclesim
>>> model = musclesim.load("models/thelen2003/ankle.urdf", "models/thelen2003/muscles.xml",
...                        age="old", sex="female")
>>> lengths, arms = model.lengths_and_moment_arms("ankle_r", [0.0, 0.1])
"""

from __future__ import annotations

import json as _json
import os as _os
from typing import Any, Dict, List, Mapping, Optional, Union

from . import _musclesim
from ._musclesim import Diagnostic, Model, ModelError, SimulationError, SimulationResult

__all__ = [
    "Diagnostic",
    "Model",
    "ModelError",
    "Outcomes",
    "SimulationError",
    "SimulationResult",
    "export_osim",
    "import_osim",
    "load",
    "reproduce",
    "run",
    "scale",
    "validate",
]
__version__: str = _musclesim.__version__

PathLike = Union[str, "_os.PathLike[str]"]


def _options(**kw: Any) -> Dict[str, Any]:
    """The keywords that are not None (the compiled functions take only those)."""
    return {k: v for k, v in kw.items() if v is not None}


def load(
    urdf: PathLike,
    muscles: PathLike,
    *,
    age: Optional[str] = None,
    sex: Optional[str] = None,
    height: Optional[float] = None,
    mass: Optional[float] = None,
    reference_height: Optional[float] = None,
    variant: Optional[str] = None,
    overrides: Optional[Mapping[str, Union[float, str, bool]]] = None,
    overrides_after: Optional[Mapping[str, Union[float, str, bool]]] = None,
) -> Model:
    """Read and compile a URDF and a muscle file for one subject.

    Parameters
    ----------
    urdf, muscles:
        The URDF and the muscle file (``muscles.xml``).
    age, sex:
        The subject, as the muscle file's subject rules name them (``"young"``, ``"old"``;
        ``"male"``, ``"female"``).
    height, mass:
        Body height in m and mass in kg (defaults from the file's rules).
    reference_height:
        The height in m the file's values describe, for scaling a model whose muscle file has
        no ``<subjects reference_height>`` to ``height`` (``--reference-height``).
    variant:
        A named variant of the muscle file (``"none"``: the file as written; default: the
        file's default variant).
    overrides:
        Settings or parameters applied before the subject rules, as ``--set`` does:
        ``{"minimum_activation": 0.01, "soleus.f0": 3000}``.
    overrides_after:
        The same, applied after the subject rules (``--set-after``).

    Raises
    ------
    ModelError
        The files have errors; ``.diagnostics`` lists them with file, line and column.
    OSError
        A file cannot be read.
    """
    return _musclesim.load(
        urdf,
        muscles,
        **_options(
            age=age,
            sex=sex,
            height=height,
            mass=mass,
            reference_height=reference_height,
            variant=variant,
            overrides=None if overrides is None else dict(overrides),
            overrides_after=None if overrides_after is None else dict(overrides_after),
        ),
    )


class Outcomes(Dict[str, float]):
    """The outcomes of :func:`run`: a dict from the CLI's outcome keys
    (``protocol.direction[.mode_speed].quantity``, as ``musclesim run --json`` prints them) to
    values in SI units (s, N m, W, rad).

    Attributes
    ----------
    series:
        The sampled curves behind the figures, by curve key, each a dict of column arrays.
    stats:
        The work done (simulations, steps, evaluations, ...).
    rows:
        One tuple per outcome: (key, protocol, direction, sweep, quantity, unit, value).
    subject, variant:
        The subject's label and the variant applied.
    """

    series: Dict[str, Dict[str, Any]]
    stats: Dict[str, Any]
    rows: List[tuple]
    subject: str
    variant: Optional[str]

    def to_pandas(self) -> Any:
        """A pandas DataFrame with one row per outcome (key, protocol, direction, sweep,
        quantity, unit, value)."""
        import pandas as pd

        return pd.DataFrame(
            self.rows,
            columns=["key", "protocol", "direction", "sweep", "quantity", "unit", "value"],
        )


def run(
    protocols: PathLike,
    *,
    age: Optional[str] = None,
    sex: Optional[str] = None,
    height: Optional[float] = None,
    mass: Optional[float] = None,
    reference_height: Optional[float] = None,
    variant: Optional[str] = None,
    overrides: Optional[Mapping[str, Union[float, str, bool]]] = None,
    overrides_after: Optional[Mapping[str, Union[float, str, bool]]] = None,
    protocol: Optional[str] = None,
    jobs: Optional[int] = None,
    rtol: Optional[float] = None,
) -> Outcomes:
    """Run every protocol of a protocol file (or the one named ``protocol``) on one subject,
    as ``musclesim run`` does; the model is the muscle file the protocol file names.

    ``jobs``: worker threads (default all cores; 1 = serial; the results are identical).
    ``rtol``: override the file's relative tolerance. The other keywords are :func:`load`'s.

    Raises ``ModelError`` for errors in the files and ``SimulationError`` when a run fails.
    """
    raw = _musclesim._run(
        protocols,
        **_options(
            age=age,
            sex=sex,
            height=height,
            mass=mass,
            reference_height=reference_height,
            variant=variant,
            overrides=None if overrides is None else dict(overrides),
            overrides_after=None if overrides_after is None else dict(overrides_after),
            protocol=protocol,
            jobs=jobs,
            rtol=rtol,
        ),
    )
    out = Outcomes((row[0], row[6]) for row in raw["values"])
    out.rows = raw["values"]
    out.series = raw["series"]
    out.stats = raw["stats"]
    out.subject = raw["subject"]
    out.variant = raw["variant"]
    return out


def reproduce(model_dir: Optional[PathLike] = None, variant: Optional[str] = None) -> Dict[str, Any]:
    """The paper's cells on the embedded model (or the model folder ``model_dir`` with
    muscles.xml, protocols.xml and paper.toml): the dict ``musclesim reproduce --json`` prints
    (default variant, or ``variant``)."""
    text = _musclesim._reproduce_json(
        None if model_dir is None else _os.fspath(model_dir), variant
    )
    result: Dict[str, Any] = _json.loads(text)
    return result


def validate(
    urdf: PathLike,
    muscles: PathLike,
    protocols: Optional[PathLike] = None,
    *,
    age: Optional[str] = None,
    sex: Optional[str] = None,
    height: Optional[float] = None,
    mass: Optional[float] = None,
    reference_height: Optional[float] = None,
    variant: Optional[str] = None,
    overrides: Optional[Mapping[str, Union[float, str, bool]]] = None,
    overrides_after: Optional[Mapping[str, Union[float, str, bool]]] = None,
) -> List[Diagnostic]:
    """Check a URDF, a muscle file and optionally a protocol file: every diagnostic found
    (errors and warnings, each with code, file, line, column, message, hint and severity), as
    ``musclesim validate`` reports them. An empty list means the files load cleanly. Raises
    ``OSError`` only when a file cannot be read."""
    return _musclesim.validate(
        urdf,
        muscles,
        protocols,
        **_options(
            age=age,
            sex=sex,
            height=height,
            mass=mass,
            reference_height=reference_height,
            variant=variant,
            overrides=None if overrides is None else dict(overrides),
            overrides_after=None if overrides_after is None else dict(overrides_after),
        ),
    )


def scale(
    urdf: PathLike,
    muscles: PathLike,
    out: PathLike,
    *,
    age: Optional[str] = None,
    sex: Optional[str] = None,
    height: Optional[float] = None,
    mass: Optional[float] = None,
    reference_height: Optional[float] = None,
    variant: Optional[str] = None,
    overrides: Optional[Mapping[str, Union[float, str, bool]]] = None,
    overrides_after: Optional[Mapping[str, Union[float, str, bool]]] = None,
) -> List[str]:
    """Write the URDF and the muscle file of one subject, every parameter resolved, into the
    folder ``out`` (as ``musclesim scale``): returns the two written paths. The written files
    load without subject options and simulate exactly like the subject built in memory.

    The subject must be said: ``age`` and ``sex`` where the file's rules define them; on a
    model without age or sex rules, ``height`` (with ``reference_height`` unless the file
    gives ``<subjects reference_height>``). A missing one is a ``ValueError`` naming it."""
    written = _musclesim.scale(
        urdf,
        muscles,
        out,
        **_options(
            age=age,
            sex=sex,
            height=height,
            mass=mass,
            reference_height=reference_height,
            variant=variant,
            overrides=None if overrides is None else dict(overrides),
            overrides_after=None if overrides_after is None else dict(overrides_after),
        ),
    )
    return [_os.fspath(p) for p in written]


def import_osim(
    model: PathLike,
    out: Optional[PathLike] = None,
    *,
    muscles: Optional[List[str]] = None,
    side: Optional[str] = None,
    lock: Optional[Mapping[str, float]] = None,
    weld_base: bool = False,
) -> Dict[str, Any]:
    """Import an OpenSim 4 model (``.osim``) as ``musclesim import`` does: a URDF, a format-2
    muscle file and the report IMPORT.md.

    Returns a dict with ``urdf_name``, ``urdf`` and ``muscles`` (the texts), ``report`` (the
    IMPORT.md text), ``rows`` (the report rows, as ``import --json`` prints them) and, when
    ``out`` is given, ``written``: the three files written into the folder ``out`` (the
    file-set rule: never over a file musclesim did not write). ``muscles`` keeps only those
    muscles, ``side`` (``"r"`` or ``"l"``) those of one side, ``lock`` holds coordinates at a
    value (rad or m), ``weld_base`` fixes a floating base. Raises ``ModelError`` with positioned
    diagnostics for what the importer refuses.
    """
    raw = _musclesim._import_osim(
        model,
        None if out is None else _os.fspath(out),
        **_options(
            muscles=None if muscles is None else list(muscles),
            side=side,
            lock=None if lock is None else dict(lock),
            weld_base=weld_base,
        ),
    )
    raw["rows"] = _json.loads(raw.pop("rows_json"))
    if "written" in raw:
        raw["written"] = [_os.fspath(p) for p in raw["written"]]
    return raw


def export_osim(
    urdf: PathLike,
    muscles: PathLike,
    out: Optional[PathLike] = None,
    *,
    age: Optional[str] = None,
    sex: Optional[str] = None,
    height: Optional[float] = None,
    mass: Optional[float] = None,
    reference_height: Optional[float] = None,
    variant: Optional[str] = None,
    overrides: Optional[Mapping[str, Union[float, str, bool]]] = None,
    overrides_after: Optional[Mapping[str, Union[float, str, bool]]] = None,
) -> Dict[str, Any]:
    """Write one subject of a model as an OpenSim 4 ``.osim``, as ``musclesim export`` does:
    :func:`load` with these options, then :meth:`Model.export_osim`. Returns a dict with
    ``osim`` (the text), ``warnings`` (Diagnostic: what is exported approximately), ``notes``
    (what is not carried: subject rules, variants) and, when ``out`` (a ``.osim`` path) is
    given, ``written``. Raises ``ModelError`` for what Thelen2003Muscle cannot hold
    (``not-representable``) and ``OSError`` for an ``out`` the output rule refuses."""
    model = load(
        urdf,
        muscles,
        age=age,
        sex=sex,
        height=height,
        mass=mass,
        reference_height=reference_height,
        variant=variant,
        overrides=overrides,
        overrides_after=overrides_after,
    )
    return model.export_osim(None if out is None else _os.fspath(out))
