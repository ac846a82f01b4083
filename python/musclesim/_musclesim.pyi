"""Type stubs of the compiled part of musclesim (import ``musclesim``, not this module)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Vector = Union[npt.ArrayLike, Mapping[str, float]]
_Excitation = Union[float, Callable[[float], float], Tuple[npt.ArrayLike, npt.ArrayLike]]
_Array = npt.NDArray[np.float64]

__version__: str

class ModelError(Exception):
    """The input files have errors; ``diagnostics`` lists every problem found."""

    diagnostics: List[Diagnostic]

class SimulationError(Exception):
    """A simulation or protocol run failed; the message names the muscle and the time."""

class Diagnostic:
    """One problem found in the input, with its place."""

    code: str
    severity: str
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    message: str
    expected: Optional[str]
    hint: Optional[str]
    def to_dict(self) -> Dict[str, Any]:
        """The diagnostic as a plain dict."""

class SimulationResult:
    """The sampled outputs of :meth:`Model.simulate`."""

    @property
    def t(self) -> _Array:
        """Sample times, s."""
    @property
    def columns(self) -> List[str]:
        """Every column name, ``time`` first."""
    @property
    def stats(self) -> Dict[str, int]:
        """Integrator work: accepted_steps, rejected_steps, rhs_evaluations."""
    def __getitem__(self, name: str) -> _Array:
        """The column ``name`` as an array."""
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    def to_dict(self) -> Dict[str, _Array]:
        """Every column by name."""
    def to_pandas(self) -> Any:
        """A pandas DataFrame indexed by time."""
    def to_sto(self, path: _Path) -> None:
        """Write an OpenSim storage file."""
    def to_csv(self, path: _Path) -> None:
        """Write a CSV file with ``#`` header comments."""

class Model:
    """A compiled musculoskeletal model for one subject (immutable)."""

    @property
    def name(self) -> str:
        """The model's name."""
    @property
    def coordinates(self) -> List[str]:
        """Coordinate names, in vector order."""
    @property
    def muscles(self) -> List[str]:
        """Muscle names, in muscle-array order."""
    @property
    def subject(self) -> Dict[str, Any]:
        """age, sex, height (m), mass (kg), length_scale, mass_scale, label."""
    @property
    def variant(self) -> Optional[str]:
        """The variant applied."""
    def export_osim(self, path: Optional[str] = None) -> Dict[str, Any]:
        """This subject as an OpenSim 4 ``.osim``, as ``musclesim export`` writes it: ``osim``
        (the text), ``warnings``, ``notes`` and, with ``path``, ``written``."""
    @property
    def gravity(self) -> _Array:
        """Gravity, m/s^2, world frame."""
    @property
    def warnings(self) -> List[Diagnostic]:
        """The warnings of the load."""
    @property
    def nq(self) -> int:
        """Number of coordinates."""
    def parameters(self, muscle: str) -> Dict[str, float]:
        """The resolved parameters of ``muscle``, SI."""
    def lengths_and_moment_arms(
        self, joint: str, angles: npt.ArrayLike, posture: Optional[_Vector] = None
    ) -> Tuple[_Array, _Array]:
        """Musculotendon lengths and moment arms, each (muscles, angles), m."""
    def dynamics(
        self,
        q: _Vector,
        v: _Vector,
        a: Optional[_Vector] = None,
        tau: Optional[_Vector] = None,
    ) -> Dict[str, _Array]:
        """mass_matrix, bias_forces, accelerations, tau."""
    def simulate(
        self,
        t_end: float,
        *,
        q0: Optional[_Vector] = None,
        v0: Optional[_Vector] = None,
        lock: Optional[Mapping[str, float]] = None,
        prescribe: Optional[Mapping[str, Tuple[float, float, float]]] = None,
        excitation: Optional[Union[_Excitation, Mapping[str, _Excitation]]] = None,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        output_interval: Optional[float] = None,
    ) -> SimulationResult:
        """Simulate for ``t_end`` s."""
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

def load(urdf: _Path, muscles: _Path, **options: Any) -> Model:
    """See :func:`musclesim.load`."""

def validate(
    urdf: _Path, muscles: _Path, protocols: Optional[_Path] = None, **options: Any
) -> List[Diagnostic]:
    """See :func:`musclesim.validate`."""

def scale(urdf: _Path, muscles: _Path, out: _Path, **options: Any) -> List[str]:
    """See :func:`musclesim.scale`."""

def _import_osim(model: _Path, out: Optional[str] = None, **options: Any) -> Dict[str, Any]: ...
def _run(protocols: _Path, **options: Any) -> Dict[str, Any]: ...
def _reproduce_json(model_dir: Optional[str] = None, variant: Optional[str] = None) -> str: ...
def _model_from_state(state: Any) -> Model: ...
