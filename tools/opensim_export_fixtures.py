#!/usr/bin/env python3
"""OpenSim 4.6 on musclesim's own export of models/thelen2003 (`musclesim export`, issue 14).

Regenerates the exported file itself: runs the release binary (target/release/musclesim, so run
`cargo build --release` first)

    musclesim export models/thelen2003/ankle.urdf models/thelen2003/muscles.xml \
        --variant opensim --out <temporary folder>/thelen2003_opensim.osim

(the default subject, young male 1.75 m; `--variant opensim` because OpenSim 4.6 refuses a
minimum activation below 0.01, which the default variant has), loads it with
`opensim.Model(path)` and `initSystem()`, and writes tests/data/opensim/export/
thelen2003_opensim.csv: every muscle's length and moment arms about knee_r and ankle_r at 28
postures (knee_r at 0, -20, -45 and -90 deg crossed with ankle_r at -40, -30, -15, 0, 10, 20 and
30 deg; each row names its posture's values). OpenSim is needed only to regenerate the fixture,
never by a test.

Usage:
    python3 -m venv /tmp/osim && /tmp/osim/bin/pip install opensim==4.6 numpy
    cargo build --release
    /tmp/osim/bin/python tools/opensim_export_fixtures.py

Conventions: SI units (m, rad); floats are Python `repr` (shortest round-trip string).
Lengths: `Muscle.getLength` after `Model.realizePosition`. Moment arms:
`Muscle.computeMomentArm(state, coordinate)` (OpenSim's MomentArmSolver; positive when the
muscle shortens as the coordinate grows). The ankle has no wraps, so OpenSim's moment arm is
-dL/dq of its length. Deterministic: same OpenSim, same musclesim, same bytes.
"""
import math
import os
import subprocess
import sys
import tempfile

import opensim as osim

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "target", "release", "musclesim")
OUT = os.path.join(ROOT, "tests", "data", "opensim", "export", "thelen2003_opensim.csv")
KNEE_DEG = [0.0, -20.0, -45.0, -90.0]
ANKLE_DEG = [-40.0, -30.0, -15.0, 0.0, 10.0, 20.0, 30.0]


def export(folder):
    path = os.path.join(folder, "thelen2003_opensim.osim")
    subprocess.run(
        [
            BINARY,
            "export",
            "models/thelen2003/ankle.urdf",
            "models/thelen2003/muscles.xml",
            "--variant",
            "opensim",
            "--out",
            path,
        ],
        cwd=ROOT,
        check=True,
    )
    return path


def main():
    if not os.path.exists(BINARY):
        sys.exit(f"{BINARY} is missing: run `cargo build --release` first")
    with tempfile.TemporaryDirectory() as folder:
        path = export(folder)
        model = osim.Model(path)
        state = model.initSystem()
    coords = model.getCoordinateSet()
    knee, ankle = coords.get("knee_r"), coords.get("ankle_r")
    muscles = model.getMuscles()
    rows = []
    k = 0
    for kd in KNEE_DEG:
        for ad in ANKLE_DEG:
            knee.setValue(state, math.radians(kd), False)
            ankle.setValue(state, math.radians(ad), False)
            model.realizePosition(state)
            for i in range(muscles.getSize()):
                m = muscles.get(i)
                rows.append(
                    (
                        k,
                        knee.getValue(state),
                        ankle.getValue(state),
                        m.getName(),
                        m.getLength(state),
                        m.computeMomentArm(state, knee),
                        m.computeMomentArm(state, ankle),
                    )
                )
            k += 1
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w") as f:
        f.write(
            "# OpenSim %s on `musclesim export models/thelen2003 --variant opensim` (default subject),\n"
            "# written by tools/opensim_export_fixtures.py. Lengths Muscle.getLength (m); moment arms\n"
            "# Muscle.computeMomentArm (m) about knee_r and ankle_r; coordinates in rad.\n"
            % osim.GetVersion()
        )
        f.write("posture,knee_r,ankle_r,muscle,length_m,arm_knee_r_m,arm_ankle_r_m\n")
        for r in rows:
            f.write("%d,%r,%r,%s,%r,%r,%r\n" % r)
    print(f"wrote {OUT}: {k} postures x {muscles.getSize()} muscles")


if __name__ == "__main__":
    main()
