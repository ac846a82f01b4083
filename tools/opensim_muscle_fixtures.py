#!/usr/bin/env python3
"""OpenSim 4.6 Thelen2003Muscle fixtures for musclesim's muscle module.

Builds a one-muscle model (a body on a slider joint along ground x; the muscle runs from the
ground origin to the body origin, so the musculotendon length equals the slider coordinate) for
the paper's young dorsiflexor and soleus (Thelen 2003, Table 2 + Table 1 young + Appendix
constants) and writes two CSV grids to tests/data/opensim/:

  opensim_thelen_fiber_velocity.csv: (muscle, activation, normalised fiber length, musculotendon
      length) -> OpenSim fiber velocity (m/s), tendon force (N), fiber-clamped flag
  opensim_thelen_equilibrium.csv: (muscle, activation, musculotendon length) -> equilibrium fiber
      length (m) from Model.equilibrateMuscles, tendon force (N)

Usage: python3 tools/opensim_muscle_fixtures.py   (needs `pip install opensim==4.6`)
"""
import csv
import math
import os

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "data", "opensim")

# name, L0 (m), Ls/L0, F0 (N), pennation (deg): Table 2, young males.
MUSCLES = [
    ("dorsiflexors", 0.090, 2.4, 1400.0, 7.0),
    ("soleus", 0.030, 8.8, 3150.0, 25.0),
]

# Table 1 young + Appendix constants.
YOUNG = dict(
    max_contraction_velocity=10.0,
    activation_time_constant=0.015,
    deactivation_time_constant=0.050,
    FmaxTendonStrain=0.04,
    FmaxMuscleStrain=0.6,
    # OpenSim's calcfal is exp(-(lceN - 1)^2 / KshapeActive): the paper's gamma enters as is.
    KshapeActive=0.45,
    KshapePassive=5.0,
    Af=0.25,
    Flen=1.4,
    fv_linear_extrap_threshold=0.95,
    minimum_activation=0.01,
)


def build(name, l0, ls_ratio, f0, pen_deg):
    model = osim.Model()
    model.setName("fixture_" + name)
    body = osim.Body("block", 1.0, osim.Vec3(0), osim.Inertia(1e-3))
    model.addBody(body)
    joint = osim.SliderJoint("slider", model.getGround(), body)
    model.addJoint(joint)
    m = osim.Thelen2003Muscle(name, f0, l0, ls_ratio * l0, math.radians(pen_deg))
    m.set_max_contraction_velocity(YOUNG["max_contraction_velocity"])
    m.set_activation_time_constant(YOUNG["activation_time_constant"])
    m.set_deactivation_time_constant(YOUNG["deactivation_time_constant"])
    m.set_FmaxTendonStrain(YOUNG["FmaxTendonStrain"])
    m.set_FmaxMuscleStrain(YOUNG["FmaxMuscleStrain"])
    m.set_KshapeActive(YOUNG["KshapeActive"])
    m.set_KshapePassive(YOUNG["KshapePassive"])
    m.set_Af(YOUNG["Af"])
    m.set_Flen(YOUNG["Flen"])
    m.set_fv_linear_extrap_threshold(YOUNG["fv_linear_extrap_threshold"])
    m.set_minimum_activation(YOUNG["minimum_activation"])
    m.addNewPathPoint("origin", model.getGround(), osim.Vec3(0, 0, 0))
    m.addNewPathPoint("insertion", body, osim.Vec3(0, 0, 0))
    model.addForce(m)
    model.finalizeConnections()
    state = model.initSystem()
    coord = joint.getCoordinate()
    coord.setLocked(state, False)
    return model, state, m, coord


def set_length(model, state, coord, lmt):
    coord.setValue(state, lmt, False)
    coord.setSpeedValue(state, 0.0)
    model.realizePosition(state)


def main():
    os.makedirs(OUT, exist_ok=True)
    fv_rows = []
    eq_rows = []
    for name, l0, ls_ratio, f0, pen_deg in MUSCLES:
        model, state, m, coord = build(name, l0, ls_ratio, f0, pen_deg)
        ls = ls_ratio * l0
        h = l0 * math.sin(math.radians(pen_deg))
        lmin = m.getMinimumFiberLength()
        # Fiber-velocity grid: fiber length, activation, tendon strain set independently.
        for a in (0.01, 0.05, 0.2, 0.5, 1.0):
            for lm_norm in (lmin / l0, 0.4, 0.6, 0.8, 0.95, 1.0, 1.1, 1.25, 1.45):
                lm = lm_norm * l0
                along = math.sqrt(max(lm * lm - h * h, 0.0))
                for strain in (-0.01, 0.002, 0.01, 0.02, 0.03, 0.04, 0.055):
                    lmt = ls * (1.0 + strain) + along
                    set_length(model, state, coord, lmt)
                    m.setActivation(state, a)
                    m.setFiberLength(state, lm)
                    model.realizeDynamics(state)
                    fv_rows.append(dict(
                        muscle=name, activation=a, normalized_fiber_length=lm_norm,
                        musculotendon_length=lmt,
                        fiber_velocity=m.getFiberVelocity(state),
                        tendon_force=m.getTendonForce(state),
                        fiber_length_used=m.getFiberLength(state),
                    ))
        # Equilibrium grid: activation and musculotendon length, slack to stretched.
        for a in (0.01, 0.05, 0.2, 0.5, 1.0):
            for k in range(13):
                lmt = ls * 0.98 + l0 * (0.1 + 0.12 * k)
                set_length(model, state, coord, lmt)
                m.setActivation(state, a)
                m.setFiberLength(state, l0)
                try:
                    model.equilibrateMuscles(state)
                except Exception as exc:  # recorded, not hidden
                    print(f"{name} a={a} lmt={lmt}: equilibrateMuscles failed: {exc}")
                    continue
                model.realizeDynamics(state)
                eq_rows.append(dict(
                    muscle=name, activation=a, musculotendon_length=lmt,
                    fiber_length=m.getFiberLength(state),
                    tendon_force=m.getTendonForce(state),
                    fiber_velocity=m.getFiberVelocity(state),
                ))
    header = "# OpenSim %s Thelen2003Muscle, generated by tools/opensim_muscle_fixtures.py\n" % osim.__version__
    for fname, rows in (("opensim_thelen_fiber_velocity.csv", fv_rows),
                        ("opensim_thelen_equilibrium.csv", eq_rows)):
        path = os.path.join(OUT, fname)
        with open(path, "w", newline="") as f:
            f.write(header)
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            for r in rows:
                w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
        print(f"wrote {len(rows)} rows to {path}")


if __name__ == "__main__":
    main()
