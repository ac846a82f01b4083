#!/usr/bin/env python3
"""Reference fixtures from Pinocchio for the dynamics tests (tests/pinocchio.rs).

Run by hand: `pip install pin` then `python3 tools/pinocchio_fixtures.py [--mimic-only]`. Writes
tests/data/dynamics/fixtures/<robot>.json. Pinocchio is never a build- or test-time dependency.

Each robot is loaded with a fixed base (no free-flyer root joint), mimic joints independent
(`ROBOTS`: the `--mimic independent` behaviour). The robots of `MIMIC_ROBOTS` are loaded again
with Pinocchio's own mimic support, `pin.buildModelFromUrdf(path, mimic=True)`, into
<robot>_mimic.json: there a mimic joint is no coordinate (q_mimic = multiplier q + offset) and
every quantity is over the independent coordinates only (Pinocchio's nv), as musclesim's
couplings give them (`model::dynamics`, issue 13 §3).
Per state: q, v, a, tau by joint name; world pose (translation, row-major rotation) of every
BODY frame (= URDF link); rnea(q, v, a); aba(q, v, tau) (with mimic joints, which Pinocchio's
ABA refuses: crba(q)^-1 (tau - nonLinearEffects(q, v))); computeGeneralizedGravity(q);
crba(q) with both triangles filled, rows and columns in the order of `joints`.
"""
import json
import sys
import pathlib

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "dynamics"
ROBOTS = [
    ("pendulum", DATA / "pendulum.urdf", 3),
    ("double_pendulum", DATA / "double_pendulum.urdf", 3),
    ("panda", DATA / "robots/panda/panda.urdf", 3),
    ("panda_arm7", DATA / "robots/panda/panda_arm7.urdf", 3),
    ("ur5", DATA / "robots/ur5/ur5.urdf", 3),
    ("solo12", DATA / "robots/solo12/solo12.urdf", 3),
    ("anymal_c", DATA / "robots/anymal_c/anymal_c.urdf", 3),
    ("talos_reduced", DATA / "robots/talos_reduced/talos_reduced.urdf", 2),
]

MIMIC_ROBOTS = [
    ("mimic_arm", DATA / "mimic_arm.urdf", 5),
    ("panda", DATA / "robots/panda/panda.urdf", 3),
]


def main():
    out_dir = DATA / "fixtures"
    out_dir.mkdir(exist_ok=True)
    # `--mimic-only`: write the mimic fixtures alone (the others stay as generated).
    plain = [] if "--mimic-only" in sys.argv else ROBOTS
    for name, path, n_states in plain:
        fixture(out_dir, name, path, n_states, mimic=False)
    for name, path, n_states in MIMIC_ROBOTS:
        fixture(out_dir, name + "_mimic", path, n_states, mimic=True)


def fixture(out_dir, name, path, n_states, mimic):
    """One robot's fixture: `n_states` random states, every quantity by coordinate name."""
    model = pin.buildModelFromUrdf(str(path), mimic=mimic)
    data = model.createData()
    rng = np.random.default_rng(20240601 + len(name))
    # The coordinates: every joint with a velocity of its own (mimic joints have nv = 0).
    joints = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
    coordinate_joints = [j for j in range(1, model.njoints) if model.joints[j].nv > 0]
    states = []
    for _ in range(n_states):
        angles = rng.uniform(-1.5, 1.5, model.nv)
        v = rng.uniform(-2.0, 2.0, model.nv)
        a = rng.uniform(-3.0, 3.0, model.nv)
        tau = rng.uniform(-5.0, 5.0, model.nv)
        q = np.zeros(model.nq)
        for j in coordinate_joints:
            jm = model.joints[j]
            x = angles[jm.idx_v]
            if jm.nq == 2:  # continuous joint: (cos, sin)
                q[jm.idx_q:jm.idx_q + 2] = [np.cos(x), np.sin(x)]
            else:
                q[jm.idx_q] = x
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        poses = {}
        for fid, frame in enumerate(model.frames):
            if frame.type == pin.FrameType.BODY:
                m = data.oMf[fid]
                poses[frame.name] = {
                    "translation": m.translation.tolist(),
                    "rotation": m.rotation.reshape(-1).tolist(),
                }
        if mimic:
            # Pinocchio 4.1's CRBA with mimic joints is wrong on a Data used before (measured:
            # up to 2.1 kg m² off J^T M J in this script's second state; right on a fresh Data,
            # to 1e-16): each algorithm gets a fresh Data.
            fresh = model.createData
        else:
            fresh = lambda: data
        rnea = pin.rnea(model, fresh(), q, v, a).copy()
        grav = pin.computeGeneralizedGravity(model, fresh(), q).copy()
        mass = pin.crba(model, fresh(), q).copy()
        mass = np.triu(mass) + np.triu(mass, 1).T
        if mimic:
            # Pinocchio's ABA refuses mimic joints: M(q)^-1 (tau - h(q, v)) from its CRBA and RNEA.
            aba = np.linalg.solve(mass, tau - pin.nonLinearEffects(model, fresh(), q, v))
        else:
            aba = pin.aba(model, data, q, v, tau).copy()
        by_name = lambda x: {model.names[j]: float(x[model.joints[j].idx_v]) for j in coordinate_joints}
        order = [model.joints[j].idx_v for j in coordinate_joints]
        states.append({
            "q": by_name(angles), "v": by_name(v), "a": by_name(a), "tau": by_name(tau),
            "poses": poses, "rnea": by_name(rnea), "aba": by_name(aba),
            "gravity_forces": by_name(grav),
            "crba": [[float(mass[i, k]) for k in order] for i in order],
        })
    doc = {
        "robot": name,
        "urdf": str(path.relative_to(ROOT)),
        "generator": f"tools/pinocchio_fixtures.py, pinocchio {pin.__version__}"
        + (", buildModelFromUrdf(mimic=True)" if mimic else ""),
        "gravity": model.gravity.linear.tolist(),
        "joints": joints,
        "states": states,
    }
    (out_dir / f"{name}.json").write_text(json.dumps(doc, separators=(",", ":")))
    print(name, model.nq, model.nv, len(poses), "frames")


if __name__ == "__main__":
    main()
