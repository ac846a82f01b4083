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

Also writes tests/data/opensim/export/thelen2003_opensim_rapid_isometric_pf.csv: the rapid
isometric plantarflexion of models/thelen2003/protocols.xml run by OpenSim's forward simulation
on the same exported file (issue 14 "Agreement": export --variant opensim ... its rapid isometric
plantarflexion agrees with ours to 0.1 % of the peak). Every coordinate locked (Coordinate
default_locked) at the protocol's posture: knee_r at its `<hold>` -20 deg, ankle_r at the test
angle +5 deg. Agonists: the muscles whose computeMomentArm about ankle_r at that posture is
negative (the direction's sign, -1; the protocol's sign rule, decided here from OpenSim's own
arms), excitation u(t) = 1 - exp(-t / 0.040); every other muscle 0.05 u(t) (PrescribedController,
ExpressionBasedFunction). Initial state: initSystem (the file's default_activation 0, which
Thelen2003Muscle clamps to its minimum_activation 0.01), then Model.equilibrateMuscles.
Manager RungeKuttaMerson at accuracy 1e-9 (re-run at 1e-10: the header gives the difference),
output every 1 ms to 1 s. moment_nm = sum_i r_i F_i (N m), r_i = computeMomentArm about ankle_r
on an unlocked copy of the state (constant: nothing moves), F_i = getTendonForce.

And tests/data/opensim/export/gait2392_leg_opensim.csv: the right leg of
gait2392_thelen2003muscle as `musclesim import --side r --weld-base` writes it (46 muscles,
the knee's spline translations as couplings, conditional and moving points), exported again by
`musclesim export` (couplings as CoordinateCouplerConstraints on coordinates of their own), loaded
by OpenSim: every muscle's length and its moment arms about hip_flexion_r, knee_angle_r and
ankle_angle_r at LEG_POSTURES postures drawn uniformly within the ranges of the independent
coordinates (numpy default_rng(LEG_SEED)); each dependent coordinate is set from its coupler's
function before realizePosition. Values to 10 significant digits; the postures (full
precision) in gait2392_leg_opensim_postures.csv.
"""
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import opensim as osim

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "target", "release", "musclesim")
OUT = os.path.join(ROOT, "tests", "data", "opensim", "export", "thelen2003_opensim.csv")
KNEE_DEG = [0.0, -20.0, -45.0, -90.0]
ANKLE_DEG = [-40.0, -30.0, -15.0, 0.0, 10.0, 20.0, 30.0]
LEG_OUT = os.path.join(ROOT, "tests", "data", "opensim", "export", "gait2392_leg_opensim.csv")
LEG_POSTURES_OUT = LEG_OUT.replace(".csv", "_postures.csv")
LEG_SOURCE = "tests/data/opensim_models/gait2392_thelen2003muscle.osim"
LEG_POSTURES = 24
LEG_SEED = 2392
LEG_ARMS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
ISO_OUT = os.path.join(ROOT, "tests", "data", "opensim", "export",
                       "thelen2003_opensim_rapid_isometric_pf.csv")
ISO_POSTURE_DEG = {"knee_r": -20.0, "ankle_r": 5.0}
ISO_SIGN = -1.0
ISO_TAU = 0.040
ISO_ANTAGONIST = 0.05
ISO_T = 1.0
ISO_DT = 0.001
ISO_ACCURACY = (1e-9, 1e-10)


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


def export_leg(folder):
    """`musclesim import --side r --weld-base` of gait2392, then `musclesim export` of it."""
    imported = os.path.join(folder, "imported")
    subprocess.run([BINARY, "import", LEG_SOURCE, "--side", "r", "--weld-base", "--out",
                    imported], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    urdf = [f for f in os.listdir(imported) if f.endswith(".urdf")]
    assert len(urdf) == 1, urdf
    path = os.path.join(folder, "gait2392_leg.osim")
    subprocess.run([BINARY, "export", os.path.join(imported, urdf[0]),
                    os.path.join(imported, "muscles.xml"), "--out", path], cwd=ROOT, check=True,
                   stderr=subprocess.DEVNULL)
    return path


def leg_couplers(model):
    cs = model.getConstraintSet()
    out = []
    for i in range(cs.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(cs.get(i))
        if c is None:
            continue
        ind = c.getIndependentCoordinateNames()
        assert ind.getSize() == 1, c.getName()
        scale = float(c.getPropertyByName("scale_factor").toString())
        out.append((c.getDependentCoordinateName(), ind.get(0), c.getFunction(), scale))
    return out


def fixture_leg():
    with tempfile.TemporaryDirectory() as folder:
        model = osim.Model(export_leg(folder))
        state = model.initSystem()
    cs = model.getCoordinateSet()
    couplers = leg_couplers(model)
    dependent = {c[0] for c in couplers}
    free = [cs.get(i).getName() for i in range(cs.getSize())
            if cs.get(i).getName() not in dependent]
    rng = np.random.default_rng(LEG_SEED)
    muscles = model.getMuscles()
    rows, postures = [], []
    for k in range(LEG_POSTURES):
        q = {c: float(rng.uniform(cs.get(c).getRangeMin(), cs.get(c).getRangeMax())) for c in free}
        for c, v in q.items():
            cs.get(c).setValue(state, v, False)
        for dep, ind, f, scale in couplers:
            cs.get(dep).setValue(state, scale * f.calcValue(osim.Vector(1, q[ind])), False)
        model.realizePosition(state)
        for i in range(muscles.getSize()):
            m = muscles.get(i)
            rows.append([k, m.getName(), m.getLength(state)]
                        + [m.computeMomentArm(state, cs.get(c)) for c in LEG_ARMS])
        postures.append([k] + [q[c] for c in free])
    with open(LEG_OUT, "w") as f:
        f.write(
            "# OpenSim %s on `musclesim import %s --side r --weld-base` exported by\n"
            "# `musclesim export`, written by tools/opensim_export_fixtures.py (see its docs):\n"
            "# %d postures uniform in the independent coordinates' ranges (default_rng(%d)), the\n"
            "# dependent ones from their couplers. Muscle.getLength (m); Muscle.computeMomentArm (m)\n"
            "# about %s; the postures in gait2392_leg_opensim_postures.csv. 10 significant digits.\n"
            % (osim.GetVersion(), LEG_SOURCE, LEG_POSTURES, LEG_SEED, ", ".join(LEG_ARMS)))
        f.write(",".join(["posture", "muscle", "length_m"] + [f"arm_{c}_m" for c in LEG_ARMS])
                + "\n")
        for r in rows:
            f.write(",".join(x if isinstance(x, str) else "%.10g" % x for x in r) + "\n")
    with open(LEG_POSTURES_OUT, "w") as f:
        f.write("# The postures of gait2392_leg_opensim.csv: each independent coordinate (rad or m),\n"
                "# as OpenSim's Coordinate.getValue after setValue (full precision, repr).\n")
        f.write(",".join(["posture"] + free) + "\n")
        for p in postures:
            f.write(",".join([str(p[0])] + [repr(x) for x in p[1:]]) + "\n")
    print(f"wrote {LEG_OUT}: {LEG_POSTURES} postures x {muscles.getSize()} muscles, "
          f"independent coordinates {' '.join(free)}")


def iso_run(path, accuracy):
    """The rapid isometric plantarflexion on the exported file (see the module docs)."""
    probe = osim.Model(path)
    pstate = probe.initSystem()
    for c, deg in ISO_POSTURE_DEG.items():
        probe.getCoordinateSet().get(c).setValue(pstate, math.radians(deg), False)
    probe.realizePosition(pstate)
    ankle_p = probe.getCoordinateSet().get("ankle_r")
    pm = probe.getMuscles()
    names = [pm.get(i).getName() for i in range(pm.getSize())]
    arms = [pm.get(i).computeMomentArm(pstate, ankle_p) for i in range(pm.getSize())]
    agonists = [n for n, a in zip(names, arms) if a * ISO_SIGN > 0]
    model = osim.Model(path)
    cs = model.getCoordinateSet()
    for c, deg in ISO_POSTURE_DEG.items():
        cs.get(c).setDefaultValue(math.radians(deg))
        cs.get(c).setDefaultLocked(True)
    ctrl = osim.PrescribedController()
    ctrl.setName("excitations")
    for n in names:
        expr = f"1 - exp(-x / {ISO_TAU})"
        if n not in agonists:
            expr = f"{ISO_ANTAGONIST} * ({expr})"
        ctrl.addActuator(model.getMuscles().get(n))
        ctrl.prescribeControlForActuator(n, osim.ExpressionBasedFunction(expr, ["x"]))
    model.addController(ctrl)
    model.finalizeConnections()
    state = model.initSystem()
    muscles = [osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(n)) for n in names]
    model.equilibrateMuscles(state)
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    state.setTime(0.0)
    manager.initialize(state)
    rows = []
    for i in range(int(round(ISO_T / ISO_DT)) + 1):
        s = state if i == 0 else manager.integrate(i * ISO_DT)
        model.realizeDynamics(s)
        forces = [m.getTendonForce(s) for m in muscles]
        row = [s.getTime(), sum(a * f for a, f in zip(arms, forces))]
        rows.append(row + forces)
    return names, agonists, arms, rows


def fixture_isometric():
    with tempfile.TemporaryDirectory() as folder:
        path = export(folder)
        (names, agonists, arms, rows), (_, _, _, check) = (
            iso_run(path, a) for a in ISO_ACCURACY)
    peak = max(abs(r[1]) for r in rows)
    dm = max(abs(a[1] - b[1]) for a, b in zip(rows, check))
    cols = ["t", "moment_nm"] + [f"{n}.tendon_force_n" for n in names]
    with open(ISO_OUT, "w") as f:
        f.write(
            "# OpenSim %s forward simulation on `musclesim export models/thelen2003 --variant opensim`\n"
            "# (default subject), written by tools/opensim_export_fixtures.py (see its docs): the\n"
            "# rapid isometric plantarflexion of models/thelen2003/protocols.xml, knee_r -20 deg and\n"
            "# ankle_r +5 deg locked; agonists (computeMomentArm about ankle_r < 0): %s, u(t) =\n"
            "# 1 - exp(-t / %r); the others 0.05 u(t). Moment arms about ankle_r (m): %s.\n"
            "# RungeKuttaMerson accuracy %r; re-run at %r: max |d moment| = %r N m (peak %r N m).\n"
            "# Values to 10 significant digits (%%.10g; the agreement asked is 0.1 %% of the peak).\n"
            % (osim.GetVersion(), " ".join(agonists), ISO_TAU,
               " ".join(f"{n}={a!r}" for n, a in zip(names, arms)),
               ISO_ACCURACY[0], ISO_ACCURACY[1], dm, peak))
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join("%.10g" % x for x in r) + "\n")
    print(f"wrote {ISO_OUT}: peak {peak:.6f} N m, accuracy re-run max diff {dm:.3e} N m")


if __name__ == "__main__":
    main()
    fixture_isometric()
    fixture_leg()
