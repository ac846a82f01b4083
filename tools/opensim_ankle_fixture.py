#!/usr/bin/env python3
"""OpenSim 4.6 protocol fixtures on musclesim's shipped ankle model (Thelen 2003).

Builds, in the OpenSim Python API, the model of models/thelen2003/ankle.urdf (read from the file:
femur_r welded to ground, knee_r a PinJoint about z, ankle_r a PinJoint about Delp's oblique axis,
subtalar_r and mtp_r WeldJoints) and the four muscles of models/thelen2003/muscles.xml as
Thelen2003Muscle (young male, Table 2; Appendix defaults; the `opensim` variant: the base file,
i.e. gastrocnemius tendon slack 8.3 L0, plus minimum activation 0.01). The gastrocnemius' second
point is an OpenSim ConditionalPathPoint on knee_r in [-0.785398, 0.174533] rad (active at the
locked -20 deg).

Runs the tests of models/thelen2003/protocols.xml, every coordinate locked (knee_r at -20 deg):
  ankle_rapid_isometric_pf.csv: ankle_r at +5 deg; excitation 1 - exp(-t / 0.040) on the
      plantarflexors (soleus, gastrocnemius, other_plantarflexors), 0.05 x that on the
      dorsiflexors; 1.0 s.
  ankle_twitch_df.csv: ankle_r at -10 deg; a 5 ms unit pulse on the dorsiflexors, 0 on the
      others; 0.6 s.
Excitations are PrescribedController ExpressionBasedFunctions (analytic). Initial state:
activation 0.01 everywhere, Model.equilibrateMuscles. Output every 1 ms (Manager.integrate to
each output time): activation, fiber length (m), tendon force (N) of each muscle and the net
ankle moment sum_i r_i F_i (N m, positive = dorsiflexion), with r_i from computeMomentArm about
ankle_r (on an unlocked copy of the state; moment arms are constant because nothing moves).

Usage: python3 tools/opensim_ankle_fixture.py   (needs `pip install opensim==4.6`)
"""
import math
import os
import xml.etree.ElementTree as ET

import opensim as osim

osim.Logger.setLevelString("warn")
osim.Logger.removeFileSink()  # no opensim.log in the working directory

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
MODEL_DIR = os.path.join(ROOT, "models", "thelen2003")
OUT = os.path.join(ROOT, "tests", "data", "opensim")

ACCURACY = 1e-9
MIN_ACTIVATION = 0.01
FV_EXTRAP = 0.95
MAX_PENNATION = math.acos(0.1)
KNEE_DEG = -20.0
DT = 0.001


def vec(s):
    return [float(x) for x in s.split()]


def read_urdf():
    root = ET.parse(os.path.join(MODEL_DIR, "ankle.urdf")).getroot()
    links = {}
    for link in root.findall("link"):
        i = link.find("inertial")
        inertia = i.find("inertia").attrib
        links[link.get("name")] = dict(
            mass=float(i.find("mass").get("value")),
            com=vec(i.find("origin").get("xyz")),
            inertia=[float(inertia[k]) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")],
        )
    joints = []
    for j in root.findall("joint"):
        o = j.find("origin")
        if o.get("rpy") and any(abs(x) > 0 for x in vec(o.get("rpy"))):
            raise SystemExit("this script assumes parallel link frames (rpy = 0)")
        axis = j.find("axis")
        joints.append(dict(
            name=j.get("name"), type=j.get("type"),
            parent=j.find("parent").get("link"), child=j.find("child").get("link"),
            xyz=vec(o.get("xyz")),
            axis=vec(axis.get("xyz")) if axis is not None else None,
        ))
    return links, joints


def read_muscles():
    root = ET.parse(os.path.join(MODEL_DIR, "muscles.xml")).getroot()
    defaults = {k: float(v) for k, v in root.find("defaults").attrib.items()}
    muscles = []
    for m in root.findall("muscle"):
        points = []
        for p in m.findall("point"):
            cond = None
            if p.get("joint"):
                cond = (p.get("joint"), float(p.get("min")), float(p.get("max")))
            points.append((p.get("link"), vec(p.get("xyz")), cond))
        muscles.append(dict(
            name=m.get("name"), f0=float(m.get("f0")), l0=float(m.get("l0")),
            ratio=float(m.get("tendon_slack_ratio")), pen_deg=float(m.get("pennation_deg")),
            points=points,
        ))
    # The `opensim` variant sets only minimum_activation; check it has not grown.
    for v in root.find("variants").findall("variant"):
        if v.get("name") == "opensim":
            sets = {s.get("name"): s.get("value") for s in v.findall("set")}
            if sets != {"minimum_activation": "0.01"}:
                raise SystemExit(f"the opensim variant changed: {sets}; update this script")
    return defaults, muscles


def rotation_z_to(axis):
    """Body-fixed XYZ angles of a rotation taking z onto `axis`."""
    r = osim.Rotation()
    n = math.sqrt(sum(a * a for a in axis))
    u = osim.Vec3(*[a / n for a in axis])
    r.setRotationFromTwoAxes(osim.UnitVec3(u), osim.CoordinateAxis(2),
                             osim.Vec3(1, 0, 0), osim.CoordinateAxis(0))
    return r.convertRotationToBodyFixedXYZ()


def build(ankle_deg, excitation):
    """Model with every coordinate locked; `excitation(name)` -> an expression in t (x)."""
    links, joints = read_urdf()
    defaults, muscles = read_muscles()
    model = osim.Model()
    model.setName("thelen2003_ankle")
    model.setGravity(osim.Vec3(-9.81, 0, 0))
    bodies = {}
    for name, l in links.items():
        ixx, iyy, izz, ixy, ixz, iyz = l["inertia"]
        b = osim.Body(name, l["mass"], osim.Vec3(*l["com"]),
                      osim.Inertia(ixx, iyy, izz, ixy, ixz, iyz))
        model.addBody(b)
        bodies[name] = b
    children = {j["child"] for j in joints}
    roots = [n for n in links if n not in children]
    assert roots == ["femur_r"], roots
    model.addJoint(osim.WeldJoint("ground_femur_r", model.getGround(), bodies["femur_r"]))
    coords = {}
    angles = {"knee_r": math.radians(KNEE_DEG), "ankle_r": math.radians(ankle_deg)}
    for j in joints:
        p, c = bodies[j["parent"]], bodies[j["child"]]
        if j["type"] == "fixed":
            jt = osim.WeldJoint(j["name"], p, osim.Vec3(*j["xyz"]), osim.Vec3(0),
                                c, osim.Vec3(0), osim.Vec3(0))
        elif j["type"] == "revolute":
            e = rotation_z_to(j["axis"])
            jt = osim.PinJoint(j["name"], p, osim.Vec3(*j["xyz"]), e, c, osim.Vec3(0), e)
            co = jt.updCoordinate()
            co.setName(j["name"])
            co.setRangeMin(-math.pi)
            co.setRangeMax(math.pi)
            co.setDefaultValue(angles[j["name"]])
            co.setDefaultLocked(True)
            coords[j["name"]] = co
        else:
            raise SystemExit(f"unsupported joint type {j['type']}")
        model.addJoint(jt)
    ctrl = osim.PrescribedController()
    ctrl.setName("excitations")
    for m in muscles:
        mus = osim.Thelen2003Muscle(m["name"], m["f0"], m["l0"], m["ratio"] * m["l0"],
                                    math.radians(m["pen_deg"]))
        mus.set_activation_time_constant(defaults["tau_act"])
        mus.set_deactivation_time_constant(defaults["tau_deact"])
        mus.set_max_contraction_velocity(defaults["vmax"])
        mus.set_FmaxMuscleStrain(defaults["eps0_muscle"])
        mus.set_Flen(defaults["flen"])
        mus.set_KshapePassive(defaults["k_pe"])
        # OpenSim's calcfal is exp(-(lceN - 1)^2 / KshapeActive): the paper's gamma as is.
        mus.set_KshapeActive(defaults["gamma"])
        mus.set_Af(defaults["a_f"])
        mus.set_FmaxTendonStrain(defaults["eps0_tendon"])
        mus.set_minimum_activation(MIN_ACTIVATION)
        mus.set_fv_linear_extrap_threshold(FV_EXTRAP)
        mus.set_maximum_pennation_angle(MAX_PENNATION)
        mus.set_ignore_tendon_compliance(False)
        mus.set_ignore_activation_dynamics(False)
        path = mus.updGeometryPath()
        for k, (link, xyz, cond) in enumerate(m["points"]):
            pname = f"{m['name']}-P{k + 1}"
            if cond is None:
                mus.addNewPathPoint(pname, bodies[link], osim.Vec3(*xyz))
            else:
                cp = osim.ConditionalPathPoint()
                cp.setName(pname)
                cp.setParentFrame(bodies[link])
                cp.setLocation(osim.Vec3(*xyz))
                cp.setCoordinate(coords[cond[0]])
                cp.setRangeMin(cond[1])
                cp.setRangeMax(cond[2])
                path.updPathPointSet().adoptAndAppend(cp)
        model.addForce(mus)
        ctrl.addActuator(mus)
        ctrl.prescribeControlForActuator(
            m["name"], osim.ExpressionBasedFunction(excitation(m["name"]), ["x"]))
    model.addController(ctrl)
    model.finalizeConnections()
    return model, [m["name"] for m in muscles]


def run(ankle_deg, excitation, duration, fname, description):
    model, names = build(ankle_deg, excitation)
    state = model.initSystem()
    ankle = model.getCoordinateSet().get("ankle_r")
    knee = model.getCoordinateSet().get("knee_r")
    assert ankle.getLocked(state) and knee.getLocked(state)
    muscles = [osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(n)) for n in names]
    for m in muscles:
        m.setActivation(state, MIN_ACTIVATION)
    model.equilibrateMuscles(state)
    # Moment arms on an unlocked copy (nothing moves, so they are constant).
    free = osim.State(state)
    ankle.setLocked(free, False)
    knee.setLocked(free, False)
    model.realizePosition(free)
    arms = [m.computeMomentArm(free, ankle) for m in muscles]
    model.realizePosition(state)
    locked_arms = [m.computeMomentArm(state, ankle) for m in muscles]
    for n, r, rl in zip(names, arms, locked_arms):
        print(f"  {n}: moment arm {r:.9f} m (locked state: {rl:.9f}), "
              f"path length {model.getMuscles().get(n).getLength(state):.9f} m")
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(ACCURACY)
    state.setTime(0.0)
    manager.initialize(state)
    rows = []
    n = int(round(duration / DT))
    for i in range(n + 1):
        t = i * DT
        s = state if i == 0 else manager.integrate(t)
        model.realizeDynamics(s)
        row = [s.getTime()]
        moment = 0.0
        for m, r in zip(muscles, arms):
            f = m.getTendonForce(s)
            row += [m.getActivation(s), m.getFiberLength(s), f]
            moment += r * f
        row.append(moment)
        rows.append(row)
    # The moment arms have not changed.
    model.realizePosition(s)
    end = osim.State(s)
    ankle.setLocked(end, False)
    knee.setLocked(end, False)
    for m, r in zip(muscles, arms):
        assert abs(m.computeMomentArm(end, ankle) - r) < 1e-12
    cols = ["time_s"]
    for nm in names:
        cols += [f"{nm}.activation", f"{nm}.fiber_length_m", f"{nm}.tendon_force_n"]
    cols.append("ankle_moment_nm")
    path = os.path.join(OUT, fname)
    with open(path, "w") as f:
        f.write(f"# Generated by tools/opensim_ankle_fixture.py with OpenSim {osim.__version__} "
                f"(Thelen2003Muscle)\n")
        f.write(f"# {description}\n")
        f.write(f"# Model: models/thelen2003/ankle.urdf + muscles.xml, young male, variant "
                f"`opensim` (gastrocnemius tendon slack 8.3 L0); knee_r locked at {KNEE_DEG} deg, "
                f"ankle_r locked at {ankle_deg} deg; gastrocnemius P2 a ConditionalPathPoint\n")
        f.write(f"# Settings: minimum_activation {MIN_ACTIVATION}, fv_linear_extrap_threshold "
                f"{FV_EXTRAP}, maximum_pennation_angle acos(0.1), constant-thickness pennation, "
                f"compliant tendon; initial activation {MIN_ACTIVATION} + equilibrateMuscles; "
                f"Manager RungeKuttaMerson, accuracy {ACCURACY}\n")
        f.write("# Moment arms about ankle_r (m): "
                + ", ".join(f"{nm} {r!r}" for nm, r in zip(names, arms)) + "\n")
        f.write("# ankle_moment_nm = sum_i r_i F_i, positive = dorsiflexion\n")
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
    print(f"wrote {len(rows)} rows to {path}")


def main():
    os.makedirs(OUT, exist_ok=True)
    pf = {"soleus", "gastrocnemius", "other_plantarflexors"}
    run(5.0, lambda n: "1 - exp(-x/0.040)" if n in pf else "0.05*(1 - exp(-x/0.040))",
        1.0, "ankle_rapid_isometric_pf.csv",
        "rapid_isometric, pf test: excitation 1 - exp(-t/0.040) on soleus, gastrocnemius, "
        "other_plantarflexors; 0.05 x that on dorsiflexors; 1.0 s")
    run(-10.0, lambda n: "step(0.005 - x)" if n == "dorsiflexors" else "0",
        0.6, "ankle_twitch_df.csv",
        "twitch, df test: excitation 1 for 0 <= t <= 0.005 s (Lepton step(0.005 - t)) on "
        "dorsiflexors, 0 on the others; 0.6 s")


if __name__ == "__main__":
    main()
