"""run, reproduce, scale against the command line; the package's surface (docstrings, stubs)."""

import json
import pathlib
import pickle

import numpy as np
import pytest

import musclesim
from conftest import MUSCLES, PROTOCOLS, REPO, URDF, cli


def test_run_equals_run_json():
    ours = musclesim.run(PROTOCOLS, age="young", sex="male", protocol="twitch", jobs=1)
    theirs = json.loads(cli("run", PROTOCOLS, "--age", "young", "--sex", "male", "--protocol", "twitch", "--jobs", "1", "--json"))
    assert dict(ours) == theirs["values"] and len(ours) > 0
    df = ours.to_pandas()
    assert len(df) == len(ours) and set(df["protocol"]) == {"twitch"}
    assert ours.series and all(isinstance(c, np.ndarray) for s in ours.series.values() for c in s.values())
    assert ours.subject.startswith("young male")


def test_run_refuses_an_unknown_protocol():
    with pytest.raises(ValueError, match="no protocol `twich`"):
        musclesim.run(PROTOCOLS, protocol="twich")


def test_reproduce_equals_reproduce_json_cell_for_cell():
    ours = musclesim.reproduce()
    theirs = json.loads(cli("reproduce", "--json"))
    for d in (ours, theirs):
        d["run"].pop("wall_seconds")
    assert ours == theirs
    assert ours["within"]["scored"] > 0


def test_scale_writes_files_that_load_as_the_subject(tmp_path):
    written = musclesim.scale(URDF, MUSCLES, tmp_path / "out", age="old", sex="female", height=1.7)
    assert [pathlib.Path(p).name for p in written] == ["ankle.urdf", "muscles.xml"]
    scaled = musclesim.load(*written)
    subject = musclesim.load(URDF, MUSCLES, age="old", sex="female", height=1.7)
    for m in subject.muscles:
        assert scaled.parameters(m) == pytest.approx(subject.parameters(m), rel=1e-12)
    with pytest.raises(ValueError, match="age and sex"):
        musclesim._musclesim.scale(URDF, MUSCLES, tmp_path / "x")


GENERIC = REPO / "tests" / "data" / "generic"


def test_scale_to_a_height_on_a_model_without_subject_rules(tmp_path):
    urdf, muscles = GENERIC / "arm.urdf", GENERIC / "muscles.xml"
    with pytest.raises(ValueError, match="give height"):
        musclesim.scale(urdf, muscles, tmp_path / "x")
    with pytest.raises(musclesim.ModelError) as e:
        musclesim.scale(urdf, muscles, tmp_path / "y", height=1.9)
    assert e.value.diagnostics[0].code == "no-reference-height"
    written = musclesim.scale(urdf, muscles, tmp_path / "out", height=1.9, reference_height=1.75)
    scaled = musclesim.load(*written)
    original = musclesim.load(urdf, muscles)
    for m in original.muscles:
        assert scaled.parameters(m)["l0"] == pytest.approx(original.parameters(m)["l0"] * 1.9 / 1.75, rel=1e-12)
    subject = musclesim.load(urdf, muscles, height=1.9, reference_height=1.75)
    again = pickle.loads(pickle.dumps(subject))
    for m in original.muscles:
        assert again.parameters(m) == subject.parameters(m) == pytest.approx(scaled.parameters(m), rel=1e-12)


def test_every_public_name_has_a_docstring():
    for name in musclesim.__all__:
        obj = getattr(musclesim, name)
        assert obj.__doc__ and obj.__doc__.strip(), name
    for cls in (musclesim.Model, musclesim.SimulationResult, musclesim.Diagnostic):
        for attr in dir(cls):
            if not attr.startswith("_"):
                assert getattr(cls, attr).__doc__, f"{cls.__name__}.{attr}"


def test_stubs_and_marker_are_installed():
    root = pathlib.Path(musclesim.__file__).parent
    assert (root / "py.typed").is_file() and (root / "_musclesim.pyi").is_file()
