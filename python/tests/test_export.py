"""Model.export_osim against `musclesim export` (the shipped ankle model)."""

import pytest

import musclesim
from conftest import MODEL, cli

URDF = MODEL / "ankle.urdf"
MUSCLES = MODEL / "muscles.xml"


def test_export_osim_writes_what_the_cli_writes(tmp_path):
    m = musclesim.load(URDF, MUSCLES, age="old", sex="female", variant="opensim")
    ours = m.export_osim(tmp_path / "py" / "ankle.osim")
    cli("export", URDF, MUSCLES, "--age", "old", "--sex", "female", "--variant", "opensim",
        "--out", tmp_path / "cli" / "ankle.osim")
    theirs = (tmp_path / "cli" / "ankle.osim").read_bytes()
    assert (tmp_path / "py" / "ankle.osim").read_bytes() == theirs
    assert ours["osim"].encode() == theirs
    assert [p.split("/")[-1] for p in ours["written"]] == ["ankle.osim"]
    assert "Thelen2003Muscle" in ours["osim"]
    # The subject rules and variants of the muscle file are not carried: the notes say so.
    assert any("rules" in n for n in ours["notes"]), ours["notes"]
    # Without a path nothing is written, and the text is the same.
    assert m.export_osim()["osim"] == ours["osim"] and "written" not in m.export_osim()


def test_export_osim_refusals(tmp_path):
    m = musclesim.load(URDF, MUSCLES, variant="opensim")
    foreign = tmp_path / "mine.osim"
    foreign.write_text("a file musclesim did not write")
    with pytest.raises(OSError):
        m.export_osim(foreign)
    assert foreign.read_text() == "a file musclesim did not write"
    fixed = musclesim.load(URDF, MUSCLES, variant="opensim",
                           overrides={"pennation_model": "fixed_angle"})
    with pytest.raises(musclesim.ModelError) as e:
        fixed.export_osim()
    assert any(d.code == "not-representable" for d in e.value.diagnostics)


def test_export_osim_takes_only_an_osim_name(tmp_path):
    m = musclesim.load(URDF, MUSCLES, variant="opensim")
    for name in [".musclesim-files", "ankle.urdf", ".osim"]:
        with pytest.raises(ValueError, match="ending in `.osim`"):
            m.export_osim(tmp_path / name)
    assert not any(tmp_path.iterdir())


def test_module_export_osim_is_load_then_export(tmp_path):
    ours = musclesim.export_osim(URDF, MUSCLES, tmp_path / "a.osim", age="old", sex="female",
                                 variant="opensim")
    m = musclesim.load(URDF, MUSCLES, age="old", sex="female", variant="opensim")
    assert ours["osim"] == m.export_osim()["osim"]
    assert (tmp_path / "a.osim").read_text() == ours["osim"]
