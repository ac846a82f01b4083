"""Shared fixtures: the repository's shipped model and the command-line binary the package's
results are compared with (``MUSCLESIM_BIN``, default ``target/release/musclesim``)."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(os.environ.get("MUSCLESIM_REPO", pathlib.Path(__file__).resolve().parents[2]))
MODEL = REPO / "models" / "thelen2003"
URDF = MODEL / "ankle.urdf"
MUSCLES = MODEL / "muscles.xml"
PROTOCOLS = MODEL / "protocols.xml"


def binary() -> pathlib.Path:
    b = pathlib.Path(os.environ.get("MUSCLESIM_BIN", REPO / "target" / "release" / "musclesim"))
    assert b.is_file(), f"the musclesim binary {b} is missing: build it (cargo build --release)"
    return b


def cli(*args: str) -> str:
    """Run the command-line tool; its standard output."""
    r = subprocess.run([str(binary()), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="session")
def old_female():
    import musclesim

    return musclesim.load(URDF, MUSCLES, age="old", sex="female")
