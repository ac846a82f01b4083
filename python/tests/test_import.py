"""import_osim against `musclesim import` (the OpenSim arm26 model of tests/data)."""

import json

import pytest

import musclesim
from conftest import REPO, cli

ARM26 = REPO / "tests" / "data" / "opensim_models" / "arm26.osim"
BAD = REPO / "tests" / "data" / "osim_bad"


def test_import_osim_writes_what_the_cli_writes(tmp_path):
    ours = musclesim.import_osim(ARM26, tmp_path / "py")
    cli("import", ARM26, "--out", tmp_path / "cli")
    names = sorted(p.name for p in (tmp_path / "cli").iterdir() if not p.name.startswith("."))
    assert sorted(p.split("/")[-1] for p in ours["written"]) == names
    for n in names:
        assert (tmp_path / "py" / n).read_bytes() == (tmp_path / "cli" / n).read_bytes(), n
    assert ours["rows"] == json.loads(cli("import", ARM26, "--check", "--json"))
    # (Loading the imported arm26 waits for the format-2 wrap elements in the muscle reader.)
    assert ours["urdf"].startswith("<?xml") and "BICshort" in ours["muscles"]


def test_import_osim_selection_and_refusals(tmp_path):
    one = musclesim.import_osim(ARM26, muscles=["BICshort"])
    assert "BICshort" in one["muscles"] and "TRIlong" not in one["muscles"] and "written" not in one
    with pytest.raises(ValueError, match="not both"):
        musclesim.import_osim(ARM26, muscles=["BICshort"], side="r")
    with pytest.raises(musclesim.ModelError) as e:
        musclesim.import_osim(BAD / "bad_number.osim")
    d = e.value.diagnostics[0]
    assert (d.code, d.line, d.column) == ("bad-number", 9, 12)
