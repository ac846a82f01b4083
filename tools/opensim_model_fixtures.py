#!/usr/bin/env python3
"""OpenSim 4.6 reference values on OpenSim's own models, for the geometry, coupling and import work.

Reads the three source models of tests/data/opensim_models/ (arm26.osim,
gait2392_thelen2003muscle.osim, leg6dof9musc.osim; CC BY 3.0, credits in that folder's README)
and writes compact CSVs to tests/data/opensim/models/. OpenSim is needed only to regenerate them,
never by a test.

Usage:
    python3.11 -m venv /tmp/osim-fix && /tmp/osim-fix/bin/pip install opensim==4.6
    /tmp/osim-fix/bin/python tools/opensim_model_fixtures.py            # every fixture
    /tmp/osim-fix/bin/python tools/opensim_model_fixtures.py grid knee  # only some (names below)
Fixture groups: grid (a, with the wrap tangent points), postures (b), knee (c), range_ends (c':
gait2392's knee extensors at and beyond the ends of knee_angle_r's range), dynamics (d),
swing (e), isometric (f: OpenSim's forward simulations, each experiment also written as a
musclesim protocol file `<key>_rapid_isometric_protocols.xml`), rules (conditional points at
their range ends, moving points beyond their coordinate's range), muscles (every Thelen2003Muscle property as OpenSim reads it).
`scan` (not in the default set) writes nothing: it prints the largest departure of OpenSim's
moment arm from -dL/dq on arm26 over the full shoulder range at 2 deg steps.
Runs headless (no visualizer is created). Deterministic: same OpenSim, same bytes.

Conventions (every file repeats the ones it uses in its `#` header):
- SI units: m, rad, s, kg, N, N m. Angles in rad even where the grid was chosen in degrees.
- Floats are Python `repr` (shortest string that round-trips the double), so nothing is rounded.
- Coordinates, muscles and bodies are named as in the .osim file (OpenSim coordinate names, e.g.
  `r_elbow_flex`, `knee_angle_r`); no file depends on a coordinate order. Wide tables list the
  coordinates in the order of the model's CoordinateSet.
- "Fixed base": the base joint's coordinates (gait2392 `ground_pelvis`: pelvis_tilt, _list,
  _rotation, _tx, _ty, _tz; leg6dof9musc `ground_pelvis`: pelvis_tilt, _tx, _ty) sit at their
  default values with zero speed and acceleration, which is what `import --weld-base` builds.
  arm26's base is already welded (`offset` WeldJoint).
- Lengths: `Muscle.getLength` (the GeometryPath length, m) after `Model.realizePosition`.
- Moment arms, two methods (both m, positive when the muscle shortens as the coordinate grows):
  `opensim_m` = `Muscle.computeMomentArm(state, coordinate)` (OpenSim's MomentArmSolver: the
  generalised force of a unit tension); `fd_m` = -(L(q + h) - L(q - h)) / (2 h) with
  h = FD_STEP rad of the named coordinate, every other coordinate unchanged, by OpenSim's own
  lengths; `fd_half_m` the same with h / 2, so `fd_m - fd_half_m` shows the finite-difference
  error (truncation ~h^2, round-off ~1e-16 L / h, and a wrap or conditional point switching
  inside [q - h, q + h] shows as a large change).
- A muscle "spans" a coordinate when the coordinate belongs to a joint on the tree path between
  the bodies its path points and wrap objects are attached to (plus the coordinates its
  conditional and moving points depend on), base coordinates excluded. In leg6dof9musc the
  patella coordinate `knee_angle_pat_r` is dependent (CoordinateCouplerConstraint `pat_angle_r`:
  knee_angle_pat_r = f(knee_angle_r), f a LinearFunction in this file); moment arms and
  dynamics are about the independent coordinates, with the dependent one moved by f (see
  `set_coupled`).
- `wraps`: the wrap objects engaged at that posture (PathWrapPoints in `getCurrentPath`), in path
  order, `;`-separated, `-` when none.
- Body poses: `Body.getTransformInGround`: `p*` the body origin in ground, `r<i><j>` the rotation
  matrix R (ground_from_body, column j = body axis j in ground). OpenSim models are y-up:
  gravity (0, -9.80665, 0) m/s^2 (arm26: (0, -9.8066, 0)).
- Random postures: numpy default_rng(SEED) (seed in each header), uniform within each varied
  coordinate's [range_min, range_max] from the file.
"""
import csv
import math
import os
import sys

import numpy as np
import opensim as osim

osim.Logger.setLevelString("error")
osim.Logger.removeFileSink()  # no opensim.log in the working directory

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
SRC = os.path.join(ROOT, "tests", "data", "opensim_models")
OUT = os.path.join(ROOT, "tests", "data", "opensim", "models")

FD_STEP = 1e-5  # rad: central-difference step of the -dL/dq moment arms (and FD_STEP / 2)
SEED = 20261217
GENERATOR = f"tools/opensim_model_fixtures.py, OpenSim {osim.__version__}"

MODELS = {
    "arm26": "arm26.osim",
    "gait2392": "gait2392_thelen2003muscle.osim",
    "leg6dof9musc": "leg6dof9musc.osim",
}
BASE_JOINT = {"arm26": None, "gait2392": "ground_pelvis", "leg6dof9musc": "ground_pelvis"}


def r(x):
    return repr(float(x))


def load(key, muscles_apply_force=True):
    model = osim.Model(os.path.join(SRC, MODELS[key]))
    if not muscles_apply_force:
        for i in range(model.getMuscles().getSize()):
            model.getMuscles().get(i).set_appliesForce(False)
    state = model.initSystem()
    return model, state


def coord_names(model):
    cs = model.getCoordinateSet()
    return [cs.get(i).getName() for i in range(cs.getSize())]


def base_coords(model, key):
    if BASE_JOINT[key] is None:
        return []
    j = model.getJointSet().get(BASE_JOINT[key])
    return [j.get_coordinates(i).getName() for i in range(j.numCoordinates())]


def couplers(model):
    """[(dependent, independent, function)] of the CoordinateCouplerConstraints (one independent)."""
    out = []
    cs = model.getConstraintSet()
    for i in range(cs.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(cs.get(i))
        if c is None:
            continue
        ind = c.getIndependentCoordinateNames()
        if ind.getSize() != 1:
            raise SystemExit(f"coupler {c.getName()}: {ind.getSize()} independent coordinates")
        scale = float(c.getPropertyByName("scale_factor").toString())
        if scale != 1.0:  # dependent = scale_factor * f(independent): not handled here
            raise SystemExit(f"coupler {c.getName()}: scale_factor {scale}")
        out.append((c.getDependentCoordinateName(), ind.get(0), c.getFunction()))
    return out


def fn_derivs(f, x):
    """value, first and second derivative of a one-argument OpenSim Function at x."""
    v = osim.Vector(1, x)
    d1 = osim.StdVectorInt()
    d1.push_back(0)
    d2 = osim.StdVectorInt()
    d2.push_back(0)
    d2.push_back(0)
    return f.calcValue(v), f.calcDerivative(d1, v), f.calcDerivative(d2, v)


def set_coupled(model, state, values):
    """Set the named coordinates (rad or m), then each dependent coordinate from its coupler."""
    cs = model.getCoordinateSet()
    for name, val in values.items():
        cs.get(name).setValue(state, val, False)
    for dep, ind, f in couplers(model):
        cs.get(dep).setValue(state, fn_derivs(f, cs.get(ind).getValue(state))[0], False)
    model.realizePosition(state)


def parent_body_of(frame):
    return frame.findBaseFrame().getName()


def tree(model):
    """child body -> (parent body, joint name)."""
    out = {}
    js = model.getJointSet()
    for i in range(js.getSize()):
        j = js.get(i)
        out[parent_body_of(j.getChildFrame())] = (parent_body_of(j.getParentFrame()), j.getName())
    return out


def chain(t, body):
    """[(body, joint)] from body up to ground."""
    out = []
    while body in t:
        parent, joint = t[body]
        out.append((body, joint))
        body = parent
    return out


def spanned(model, key, muscle):
    """Independent, non-base coordinates the muscle spans (see the module docstring)."""
    t = tree(model)
    gp = muscle.getGeometryPath()
    bodies, extra = set(), set()
    pps = gp.getPathPointSet()
    for i in range(pps.getSize()):
        pt = pps.get(i)
        bodies.add(parent_body_of(pt.getParentFrame()))
        cp = osim.ConditionalPathPoint.safeDownCast(pt)
        if cp is not None:
            extra.add(cp.getCoordinate().getName())
        mp = osim.MovingPathPoint.safeDownCast(pt)
        if mp is not None:
            for c in (mp.getXCoordinate(), mp.getYCoordinate(), mp.getZCoordinate()):
                extra.add(c.getName())
    ws = gp.getWrapSet()
    for i in range(ws.getSize()):
        bodies.add(parent_body_of(ws.get(i).getWrapObject().getFrame()))
    chains = [chain(t, b) for b in bodies]
    common = set.intersection(*[set(j for _, j in c) for c in chains])
    joints = set(j for c in chains for _, j in c) - common
    js = model.getJointSet()
    names = set()
    for jn in joints:
        j = js.get(jn)
        for k in range(j.numCoordinates()):
            names.add(j.get_coordinates(k).getName())
    names |= extra
    dep = {d: i for d, i, _ in couplers(model)}
    names = {dep.get(n, n) for n in names} - set(base_coords(model, key))
    order = coord_names(model)
    return sorted(names, key=order.index)


def engaged_wraps(muscle, state):
    cp = muscle.getGeometryPath().getCurrentPath(state)
    names = []
    for i in range(cp.getSize()):
        w = osim.PathWrapPoint.safeDownCast(cp.get(i))
        if w is not None and (not names or names[-1] != w.getWrapObject().getName()):
            names.append(w.getWrapObject().getName())
    return ";".join(names) if names else "-"


def moment_arms(model, state, muscles, spans, q):
    """{(muscle, coordinate): (opensim, fd(h), fd(h/2))} at posture q (dict of every varied coord)."""
    cs = model.getCoordinateSet()
    set_coupled(model, state, q)
    out = {}
    for m in muscles:
        for c in spans[m.getName()]:
            out[(m.getName(), c)] = [m.computeMomentArm(state, cs.get(c))]
    coords = sorted({c for m in muscles for c in spans[m.getName()]})
    for c in coords:
        for h in (FD_STEP, FD_STEP / 2):
            lengths = []
            for sgn in (1.0, -1.0):
                p = dict(q)
                p[c] = q[c] + sgn * h
                set_coupled(model, state, p)
                lengths.append({m.getName(): m.getLength(state) for m in muscles})
            for m in muscles:
                if c in spans[m.getName()]:
                    n = m.getName()
                    out[(n, c)].append(-(lengths[0][n] - lengths[1][n]) / (2 * h))
    set_coupled(model, state, q)
    return out


def header(f, lines):
    for line in lines:
        f.write(f"# {line}\n" if line else "#\n")


def write_csv(name, head, columns, rows):
    path = os.path.join(OUT, name)
    with open(path, "w", newline="") as f:
        header(f, [f"generated by {GENERATOR}"] + head)
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        w.writerows(rows)
    print(f"wrote {os.path.relpath(path, ROOT)} ({len(rows)} rows, {os.path.getsize(path)} bytes)")


MA_CONVENTION = [
    "length_m: Muscle.getLength (m). opensim_m: Muscle.computeMomentArm (m). fd_m, fd_half_m:",
    f"-(L(q+h)-L(q-h))/(2h) with h = {FD_STEP} rad and h/2 on OpenSim's own lengths (m); positive",
    "= the muscle shortens as the coordinate grows. wraps: wrap objects engaged (PathWrapPoints of",
    "getCurrentPath), path order, ';'-separated, '-' none.",
]


def discrepancy_rows(model_key, ma):
    """Per (muscle, coordinate): max |opensim - fd|, where, and max |fd - fd_half|."""
    worst = {}
    for (posture, m, c), (os_, fd, fdh) in ma.items():
        d = abs(os_ - fd)
        w = worst.setdefault((m, c), [0.0, None, 0.0])
        if d >= w[0]:
            w[0], w[1] = d, posture
        w[2] = max(w[2], abs(fd - fdh))
    return [[model_key, m, c, r(w[0]), w[1], r(w[2])] for (m, c), w in sorted(worst.items())]


DISCREPANCY_COLUMNS = ["model", "muscle", "coordinate", "max_abs_opensim_minus_fd_m",
                       "at_posture", "max_abs_fd_minus_fd_half_m"]


# ---------------------------------------------------------------------------------------------
# (a) arm26 grid: elbow 0..130 deg x shoulder -30..90 deg
# ---------------------------------------------------------------------------------------------
ARM_ELBOW_DEG = list(range(0, 131, 10))
ARM_SHOULDER_DEG = list(range(-30, 91, 10))


def fixture_grid():
    model, state = load("arm26")
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    spans = {m.getName(): ["r_shoulder_elev", "r_elbow_flex"] for m in muscles}
    rows, wrows, ma_all = [], [], {}
    for sh in ARM_SHOULDER_DEG:
        for el in ARM_ELBOW_DEG:
            q = {"r_shoulder_elev": math.radians(sh), "r_elbow_flex": math.radians(el)}
            ma = moment_arms(model, state, muscles, spans, q)
            posture = f"sh{sh}_el{el}"
            for m in muscles:
                n = m.getName()
                length = m.getLength(state)
                wraps = engaged_wraps(m, state)
                wrows += [[r(q["r_shoulder_elev"]), r(q["r_elbow_flex"]), n] + w
                          for w in wrap_points(m, state)]
                for c in spans[n]:
                    os_, fd, fdh = ma[(n, c)]
                    ma_all[(posture, n, c)] = (os_, fd, fdh)
                    rows.append([r(q["r_shoulder_elev"]), r(q["r_elbow_flex"]), n, c, r(length),
                                 r(os_), r(fd), r(fdh), wraps])
    write_csv("arm26_grid.csv", [
        "arm26.osim with all four wrap objects (TRI, TRIlonghh, BIClonghh, TRIlongglen) as in the file.",
        f"Grid: r_elbow_flex {ARM_ELBOW_DEG[0]}..{ARM_ELBOW_DEG[-1]} deg step 10 x r_shoulder_elev "
        f"{ARM_SHOULDER_DEG[0]}..{ARM_SHOULDER_DEG[-1]} deg step 10 ({len(ARM_ELBOW_DEG)} x "
        f"{len(ARM_SHOULDER_DEG)} postures), stored in rad; every muscle about both coordinates.",
    ] + MA_CONVENTION,
        ["r_shoulder_elev", "r_elbow_flex", "muscle", "coordinate", "length_m", "opensim_m", "fd_m",
         "fd_half_m", "wraps"], rows)
    write_csv("arm26_grid_wrap_points.csv", [
        "arm26.osim, the postures of arm26_grid.csv (rad): for every wrap engaged on a muscle, the",
        "two PathWrapPoints of getCurrentPath (where the path leaves the straight line and where it",
        "rejoins it, in path order), each getLocation in the wrap object's body frame (m), and",
        "wrap_length_m: PathWrapPoint.getWrapLength of the second, the length of the path on the",
        "surface between them (m)."],
        ["r_shoulder_elev", "r_elbow_flex", "muscle", "wrap", "body", "p1x", "p1y", "p1z", "p2x",
         "p2y", "p2z", "wrap_length_m"], wrows)
    write_wrap_objects(model, muscles)
    return discrepancy_rows("arm26_grid", {(p, m, c): v for (p, m, c), v in ma_all.items()})


def write_wrap_objects(model, muscles):
    seen = {}
    for m in muscles:
        ws = m.getGeometryPath().getWrapSet()
        for k in range(ws.getSize()):
            seen.setdefault(ws.get(k).getWrapObject().getName(), ws.get(k).getWrapObject())
    rows = []
    for name, wo in seen.items():
        cls = wo.getConcreteClassName()
        radius = length = ""
        dims = ["", "", ""]
        if cls == "WrapCylinder":
            w = osim.WrapCylinder.safeDownCast(wo)
            radius, length = r(w.get_radius()), r(w.get_length())
        elif cls == "WrapEllipsoid":
            d = osim.WrapEllipsoid.safeDownCast(wo).get_dimensions()
            dims = [r(d.get(k)) for k in range(3)]
        else:
            raise SystemExit(f"{name}: {cls} not expected in arm26")
        x = wo.getTransform()
        rows.append([name, cls, parent_body_of(wo.getFrame()), wo.get_quadrant()]
                    + [r(wo.get_translation().get(k)) for k in range(3)]
                    + [r(wo.get_xyz_body_rotation().get(k)) for k in range(3)]
                    + [r(x.R().get(i, j)) for i in range(3) for j in range(3)]
                    + [radius, length] + dims)
    write_csv("arm26_wrap_objects.csv", [
        "arm26.osim's wrap objects as OpenSim 4.6 reads them: body, quadrant, translation t (m)",
        "and xyz_body_rotation (rad, body-fixed X-Y-Z) of the wrap frame in the body frame;",
        "r<i><j>: OpenSim's own WrapObject.getTransform rotation (body_from_wrap = Rx Ry Rz);",
        "cylinders: radius and length (m, the z extent, centred); ellipsoids: radii a, b, c (m)."],
        ["name", "class", "body", "quadrant", "tx", "ty", "tz", "rot_x", "rot_y", "rot_z"]
        + [f"r{i}{j}" for i in range(3) for j in range(3)]
        + ["radius", "length", "a", "b", "c"], rows)


def wrap_points(muscle, state):
    """[[wrap, body, p1 xyz, p2 xyz, wrap length]] of each engaged wrap, in path order."""
    cp = muscle.getGeometryPath().getCurrentPath(state)
    pts = []
    for i in range(cp.getSize()):
        w = osim.PathWrapPoint.safeDownCast(cp.get(i))
        if w is not None:
            pts.append(w)
    if len(pts) % 2:
        raise SystemExit(f"{muscle.getName()}: an odd number of wrap points")
    out = []
    for a, b in zip(pts[::2], pts[1::2]):
        if a.getWrapObject().getName() != b.getWrapObject().getName():
            raise SystemExit(f"{muscle.getName()}: wrap points of two surfaces interleave")
        la, lb = a.getLocation(state), b.getLocation(state)
        out.append([a.getWrapObject().getName(), parent_body_of(a.getParentFrame())]
                   + [r(la.get(k)) for k in range(3)] + [r(lb.get(k)) for k in range(3)]
                   + [r(b.getWrapLength(state))])
    return out


# ---------------------------------------------------------------------------------------------
# (b) random postures: body poses, lengths, moment arms
# ---------------------------------------------------------------------------------------------
N_POSTURES = 40


def varied_coords(model, key):
    """Coordinates drawn at random: every independent, non-base coordinate the kept side needs."""
    dep = {d for d, _, _ in couplers(model)}
    names = [c for c in coord_names(model) if c not in base_coords(model, key) and c not in dep]
    if key == "gait2392":  # right side: right leg and lumbar (the right trunk muscles span it)
        names = [c for c in names if not c.endswith("_l")]
    return names


def kept_muscles(model, key):
    ms = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    if key == "gait2392":
        ms = [m for m in ms if m.getName().endswith("_r")]
    return ms


def fixture_postures(key):
    model, state = load(key)
    cs = model.getCoordinateSet()
    varied = varied_coords(model, key)
    muscles = kept_muscles(model, key)
    spans = {m.getName(): spanned(model, key, m) for m in muscles}
    rng = np.random.default_rng(SEED + sum(map(ord, key)))
    defaults = {c: cs.get(c).getDefaultValue() for c in coord_names(model)}
    all_names = coord_names(model)
    prow, brow, mrow, ma_all = [], [], [], {}
    bodies = [model.getBodySet().get(i) for i in range(model.getBodySet().getSize())]
    for k in range(N_POSTURES):
        q = dict(defaults)
        for c in varied:
            q[c] = float(rng.uniform(cs.get(c).getRangeMin(), cs.get(c).getRangeMax()))
        ma = moment_arms(model, state, muscles, spans, q)
        prow.append([k] + [r(cs.get(c).getValue(state)) for c in all_names])
        for b in bodies:
            t = b.getTransformInGround(state)
            p, rot = t.p(), t.R()
            brow.append([k, b.getName()] + [r(p.get(i)) for i in range(3)]
                        + [r(rot.get(i, j)) for i in range(3) for j in range(3)])
        for m in muscles:
            n = m.getName()
            mrow.append([k, n, r(m.getLength(state)), engaged_wraps(m, state)])
            for c in spans[n]:
                ma_all[(k, n, c)] = ma[(n, c)]
    marow = [[k, n, c, r(v[0]), r(v[1]), r(v[2])] for (k, n, c), v in ma_all.items()]
    fixed = [c for c in all_names if c not in varied]
    base_note = {
        "arm26": "arm26 (base already welded: WeldJoint `offset`), every coordinate varied.",
        "gait2392": f"gait2392_thelen2003muscle, right side: the {len(muscles)} muscles ending in _r; varied: the right "
                    "leg and lumbar coordinates; fixed at their defaults: the pelvis (base, = "
                    "--weld-base) and the left leg.",
        "leg6dof9musc": "leg6dof9musc: the pelvis (base, = --weld-base) fixed at its defaults; "
                        "knee_angle_pat_r set from its coupler (identity LinearFunction of knee_angle_r).",
    }[key]
    head = [base_note,
            f"{N_POSTURES} postures, numpy default_rng({SEED} + sum of the key's character codes, key "
            f"'{key}'), uniform in [range_min, range_max] of: {' '.join(varied)}.",
            f"Fixed at default: {' '.join(fixed) if fixed else '(none)'}."]
    write_csv(f"{key}_postures.csv", head + ["Every coordinate's value (rad or m) per posture."],
              ["posture"] + all_names, prow)
    write_csv(f"{key}_body_poses.csv", head + [
        "Body.getTransformInGround: px,py,pz body origin in ground (m); r<i><j> rotation matrix",
        "ground_from_body (column j = body axis j in ground)."],
        ["posture", "body", "px", "py", "pz"] + [f"r{i}{j}" for i in range(3) for j in range(3)],
        brow)
    write_csv(f"{key}_lengths.csv", head + MA_CONVENTION[:1] + MA_CONVENTION[2:],
              ["posture", "muscle", "length_m", "wraps"], mrow)
    write_csv(f"{key}_moment_arms.csv", head + [
        "Every muscle about every coordinate it spans (tree path between its points' and wrap",
        "objects' bodies, plus conditional/moving point coordinates; base excluded; dependent",
        "coordinates mapped to their independent one)."] + MA_CONVENTION,
        ["posture", "muscle", "coordinate", "opensim_m", "fd_m", "fd_half_m"], marow)
    return discrepancy_rows(key, ma_all)


# ---------------------------------------------------------------------------------------------
# (c) gait2392 right knee sweep: -120..10 deg, other coordinates at defaults
# ---------------------------------------------------------------------------------------------
KNEE_STEP_DEG = 0.5


def transform(body, state):
    t = body.getTransformInGround(state)
    p, rot = t.p(), t.R()
    return (np.array([p.get(i) for i in range(3)]),
            np.array([[rot.get(i, j) for j in range(3)] for i in range(3)]))


KNEE_HEAD = {
    "gait2392": ["gait2392_thelen2003muscle: knee_angle_r from -120 to 10 deg in steps of "
                 f"{KNEE_STEP_DEG} deg (stored in rad); every other coordinate at its default value",
                 "(pelvis at its defaults as with --weld-base; hip, ankle, subtalar, mtp, lumbar 0)."],
    "leg6dof9musc": ["leg6dof9musc: knee_angle_r from -120 to 10 deg in steps of "
                     f"{KNEE_STEP_DEG} deg (stored in rad); knee_angle_pat_r from its coupler (= knee_angle_r);",
                     "every other coordinate at its default value (pelvis as with --weld-base; "
                     "hip_flexion_r -0.17539924, ankle_angle_r 0.09735134)."],
}


def fixture_knee(key="gait2392"):
    model, state = load(key)
    cs = model.getCoordinateSet()
    muscles = [m for m in kept_muscles(model, key)
               if "knee_angle_r" in spanned(model, key, m)]
    spans = {m.getName(): ["knee_angle_r"] for m in muscles}
    defaults = {c: cs.get(c).getDefaultValue() for c in coord_names(model)}
    bs = model.getBodySet()
    pairs = [("femur_r", "tibia_r", "")]
    if bs.contains("patella_r"):
        pairs.append(("tibia_r", "patella_r", "patella_"))
    moving = []
    for m in muscles:
        pps = m.getGeometryPath().getPathPointSet()
        for i in range(pps.getSize()):
            mp = osim.MovingPathPoint.safeDownCast(pps.get(i))
            if mp is not None:
                moving.append((m.getName(), mp))
    rows, krows, ma_all = [], [], {}
    n = int(round((10 - (-120)) / KNEE_STEP_DEG))
    for k in range(n + 1):
        deg = -120 + k * KNEE_STEP_DEG
        q = dict(defaults)
        q["knee_angle_r"] = math.radians(deg)
        ma = moment_arms(model, state, muscles, spans, q)
        for m in muscles:
            os_, fd, fdh = ma[(m.getName(), "knee_angle_r")]
            ma_all[(f"knee{deg}", m.getName(), "knee_angle_r")] = (os_, fd, fdh)
            rows.append([r(q["knee_angle_r"]), m.getName(), r(m.getLength(state)), r(os_), r(fd),
                         r(fdh)])
        row = [r(q["knee_angle_r"])]
        for parent, child, _ in pairs:
            pf, rf = transform(bs.get(parent), state)
            pt, rt = transform(bs.get(child), state)
            p_rel = rf.T @ (pt - pf)
            r_rel = rf.T @ rt
            row += [r(x) for x in p_rel] + [r(r_rel[i, j]) for i in range(3) for j in range(3)]
        for _, mp in moving:
            loc = mp.getLocation(state)
            row += [r(loc.get(i)) for i in range(3)]
        krows.append(row)
    head = KNEE_HEAD[key] + [
        "Muscles: every right-side muscle spanning knee_angle_r: " + " ".join(
            m.getName() for m in muscles) + ".",
    ]
    write_csv(f"{key}_knee_sweep.csv", head + MA_CONVENTION[:3],
              ["knee_angle_r", "muscle", "length_m", "opensim_m", "fd_m", "fd_half_m"], rows)
    pose_head = [
        "tibia_r pose in femur_r's body frame (the CustomJoint knee_r: rotation about z and",
        "translations x, y as SimmSplines of knee_angle_r): p* origin of tibia_r in femur_r (m),",
        "r<i><j> rotation femur_from_tibia. <muscle>_<x|y|z>: each MovingPathPoint's",
        "getLocation in tibia_r (m)."]
    if key != "gait2392":
        pose_head = [
            "tibia_r pose in femur_r's body frame (CustomJoint knee_r: rotation about z, "
            "translations x, y MultiplierFunctions of SimmSplines of knee_angle_r): p* origin of",
            "tibia_r in femur_r (m), r<i><j> rotation femur_from_tibia; patella_* the same for",
            "patella_r in tibia_r (CustomJoint tib_pat_r of knee_angle_pat_r). <muscle>_<x|y|z>:",
            "each MovingPathPoint's getLocation in tibia_r (m)."]
    cols = ["knee_angle_r"]
    for _, _, prefix in pairs:
        cols += [f"{prefix}p{a}" for a in "xyz"] + [f"{prefix}r{i}{j}" for i in range(3)
                                                    for j in range(3)]
    write_csv(f"{key}_knee_kinematics.csv", head[:2] + pose_head,
              cols + [f"{n}_{a}" for n, _ in moving for a in "xyz"], krows)
    return discrepancy_rows(f"{key}_knee_sweep", ma_all)


# ---------------------------------------------------------------------------------------------
# (c') the knee extensors at and beyond the ends of knee_angle_r's range (MovingPathPoints clamp)
# ---------------------------------------------------------------------------------------------
RANGE_END_MUSCLES = ["rect_fem_r", "vas_med_r", "vas_int_r", "vas_lat_r"]
# rad outward from each end of the range (negative = inside). The exact end (0) and offsets of at
# least 100 FD steps, so no central-difference stencil but the end's straddles the end.
RANGE_END_OFFSETS = (-0.1, -0.01, -1e-3, 0.0, 1e-3, 0.01, 0.05, 0.1, 0.2, 0.3)


def fixture_range_ends(key="gait2392"):
    """gait2392's knee extensors (MovingPathPoints of knee_angle_r) at and beyond its range."""
    model, state = load(key)
    cs = model.getCoordinateSet()
    knee = cs.get("knee_angle_r")
    lo, hi = knee.getRangeMin(), knee.getRangeMax()
    muscles = [model.getMuscles().get(n) for n in RANGE_END_MUSCLES]
    spans = {m.getName(): ["knee_angle_r"] for m in muscles}
    defaults = {c: cs.get(c).getDefaultValue() for c in coord_names(model)}
    rows = []
    for end, val in (("min", lo), ("max", hi)):
        for d in RANGE_END_OFFSETS:
            q = dict(defaults)
            q["knee_angle_r"] = val - d if end == "min" else val + d
            ma = moment_arms(model, state, muscles, spans, q)
            for m in muscles:
                os_, fd, fdh = ma[(m.getName(), "knee_angle_r")]
                rows.append([end, r(d), r(q["knee_angle_r"]), m.getName(), r(m.getLength(state)),
                             r(os_), r(fd), r(fdh)])
    head = [
        f"{MODELS[key]} (right side): every other coordinate at its default value (base as",
        f"--weld-base). knee_angle_r at and beyond each end of its range (range_min {r(lo)},",
        f"range_max {r(hi)} rad; clamped=false, so setValue does not clamp it): knee_angle_r =",
        "the end moved outward by offset_rad (negative = inside the range). Muscles: the knee",
        "extensors with MovingPathPoints (" + " ".join(RANGE_END_MUSCLES) + ").",
    ] + MA_CONVENTION[:2] + ["= the muscle shortens as the coordinate grows."]
    write_csv(f"{key}_knee_range_ends.csv", head,
              ["end", "offset_rad", "knee_angle_r", "muscle", "length_m", "opensim_m", "fd_m",
               "fd_half_m"], rows)


# ---------------------------------------------------------------------------------------------
# (d) inverse dynamics, gravity forces, mass matrix (muscles apply no force)
# ---------------------------------------------------------------------------------------------
DYN = {
    "arm26": ["r_shoulder_elev", "r_elbow_flex"],
    "leg6dof9musc": ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"],
    "gait2392": ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r",
                 "ankle_angle_r"],
}
N_DYN_STATES = 5
QDOT_MAX = 2.0  # rad/s
QDDOT_MAX = 5.0  # rad/s^2


def u_index(model, state, name):
    nu = state.getNU()
    state.setU(osim.Vector(nu, 0.0))
    model.getCoordinateSet().get(name).setSpeedValue(state, 1.0)
    u = state.getU()
    hits = [i for i in range(nu) if u.get(i) != 0.0]
    if len(hits) != 1:
        raise SystemExit(f"{name}: speed maps onto mobilities {hits}")
    state.setU(osim.Vector(nu, 0.0))
    return hits[0]


def inverse_dynamics(model, state, q, qdot, qddot, index):
    """OpenSim's residual generalised forces (InverseDynamicsSolver: constraints ignored)."""
    cs = model.getCoordinateSet()
    nu = state.getNU()
    state.setU(osim.Vector(nu, 0.0))
    for c, v in q.items():
        cs.get(c).setValue(state, v, False)
    for c, v in qdot.items():
        cs.get(c).setSpeedValue(state, v)
    model.realizeVelocity(state)
    udot = osim.Vector(nu, 0.0)
    for c, v in qddot.items():
        udot.set(index[c], v)
    tau = osim.InverseDynamicsSolver(model).solve(state, udot)
    return {c: tau.get(index[c]) for c in index}


def fixture_dynamics(key):
    model, state = load(key, muscles_apply_force=False)
    cs = model.getCoordinateSet()
    ind = DYN[key]
    cpl = [(d, i, f) for d, i, f in couplers(model) if i in ind]
    mob = list(ind) + [d for d, _, _ in cpl]
    index = {c: u_index(model, state, c) for c in mob}
    rng = np.random.default_rng(SEED + 7 + sum(map(ord, key)))
    defaults = {c: cs.get(c).getDefaultValue() for c in coord_names(model)}
    srows, mrows = [], []
    matter = model.getMatterSubsystem()
    for k in range(N_DYN_STATES):
        q = dict(defaults)
        qd, qdd = {}, {}
        for c in ind:
            q[c] = float(rng.uniform(cs.get(c).getRangeMin(), cs.get(c).getRangeMax()))
            qd[c] = float(rng.uniform(-QDOT_MAX, QDOT_MAX))
            qdd[c] = float(rng.uniform(-QDDOT_MAX, QDDOT_MAX))
        jac = {}  # d(dependent)/d(independent)
        for d, i, f in cpl:
            v, d1, d2 = fn_derivs(f, q[i])
            q[d], qd[d], qdd[d] = v, d1 * qd[i], d2 * qd[i] ** 2 + d1 * qdd[i]
            jac[d] = (i, d1)
        tau = inverse_dynamics(model, state, q, qd, qdd, index)
        bias = inverse_dynamics(model, state, q, qd, {c: 0.0 for c in mob}, index)
        grav = inverse_dynamics(model, state, q, {c: 0.0 for c in mob}, {c: 0.0 for c in mob},
                                index)
        model.realizePosition(state)
        mm = osim.Matrix()
        matter.calcM(state, mm)
        m_mob = {(a, b): mm.get(index[a], index[b]) for a in mob for b in mob}
        # J: mobility speeds = J independent speeds (identity plus the couplers' slopes)
        J = {(a, b): (1.0 if a == b else 0.0) for a in mob for b in ind}
        for d, (i, d1) in jac.items():
            J[(d, i)] = d1

        def project(vec):
            return {b: sum(J[(a, b)] * vec[a] for a in mob) for b in ind}

        spaces = [("independent", ind, project(tau), project(bias), project(grav),
                   {(b1, b2): sum(J[(a1, b1)] * m_mob[(a1, a2)] * J[(a2, b2)] for a1 in mob
                                  for a2 in mob) for b1 in ind for b2 in ind})]
        if cpl:
            spaces.append(("mobility", mob, tau, bias, grav, m_mob))
        for space, names, t, b, g, m in spaces:
            for c in names:
                srows.append([k, space, c, r(q[c]), r(qd[c]), r(qdd[c]), r(t[c]), r(b[c]),
                              r(g[c])])
            for c1 in names:
                for c2 in names:
                    mrows.append([k, space, c1, c2, r(m[(c1, c2)])])
    fixed = [c for c in coord_names(model) if c not in mob]
    head = [
        f"{MODELS[key]}: {N_DYN_STATES} states, numpy default_rng({SEED} + 7 + sum of the "
        f"character codes of '{key}'): q uniform in each coordinate's range, qdot in "
        f"+-{QDOT_MAX} rad/s, qddot in +-{QDDOT_MAX} rad/s^2, for {' '.join(ind)};",
        f"every other coordinate ({' '.join(fixed)}) at its default value with zero speed and",
        "acceleration. Muscles set appliesForce=false (no force of any kind: no passive force);",
        "the only other force in the file is gravity. Units: N m (N for a translation).",
        "inverse_dynamics = InverseDynamicsSolver.solve(state, udot) (generalised forces that",
        "produce qddot, constraints ignored); bias = the same with qddot = 0 (Coriolis,",
        "centrifugal and gravity); gravity = the same with qdot = qddot = 0 (the generalised force",
        "that holds the posture against gravity, Pinocchio's computeGeneralizedGravity sign);",
        "mass matrix: SimbodyMatterSubsystem.calcM, rows and columns picked by coordinate name.",
        "Why these equal the fixed-base quantities: the base coordinates sit at fixed values with",
        "zero speed and acceleration, so every body's motion and every term of the rows and",
        "columns of the kept coordinates are those of the model with the base welded at those",
        "values (a mass-matrix entry M_ij sums over the bodies moved by both i and j; base rows",
        "only carry the reaction, dropped here). Branches not kept (left leg, torso) sit still and",
        "share no body with the kept coordinates' subtrees, so they add nothing to these rows.",
    ]
    if cpl:
        head += [
            "space=mobility: OpenSim's own mobilities, including the dependent coordinate(s) "
            + " ".join(f"{d} = f({i})" for d, i, _ in cpl) + " with q, qdot = f' qdot_i,",
            "qddot = f'' qdot_i^2 + f' qddot_i from the CoordinateCouplerConstraint's function;",
            "space=independent: projected onto the independent coordinates with J (identity plus",
            "f' in the (dependent, independent) entry): tau = J^T tau_mob, M = J^T M_mob J.",
        ]
    else:
        head += ["space=independent only: no coupler constraint touches these coordinates "
                 "(gait2392's knee translations are inside the CustomJoint's mobilizer)."]
    write_csv(f"{key}_dynamics.csv", head,
              ["state", "space", "coordinate", "q", "qdot", "qddot", "inverse_dynamics", "bias",
               "gravity"], srows)
    write_csv(f"{key}_mass_matrix.csv", head[:3] + ["Mass matrix entries (kg m^2, kg m, kg)."],
              ["state", "space", "row", "column", "value"], mrows)


# ---------------------------------------------------------------------------------------------
# (e) passive knee swing of the gait2392 right leg
# ---------------------------------------------------------------------------------------------
SWING_HIP_DEG = 45.0
SWING_KNEE0_DEG = -10.0
SWING_T = 1.0
SWING_DT = 0.001
SWING_ACCURACY = (1e-10, 1e-12)


def gravity_pe(model, state):
    g = model.getGravity()
    g = np.array([g.get(i) for i in range(3)])
    pe = 0.0
    bs = model.getBodySet()
    for i in range(bs.getSize()):
        b = bs.get(i)
        c = b.findStationLocationInGround(state, b.getMassCenter())
        pe -= b.getMass() * float(g @ np.array([c.get(k) for k in range(3)]))
    return pe


def swing(accuracy):
    model = osim.Model(os.path.join(SRC, MODELS["gait2392"]))
    for i in range(model.getMuscles().getSize()):
        model.getMuscles().get(i).set_appliesForce(False)
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        c = cs.get(i)
        if c.getName() == "hip_flexion_r":
            c.setDefaultValue(math.radians(SWING_HIP_DEG))
        if c.getName() == "knee_angle_r":
            c.setDefaultValue(math.radians(SWING_KNEE0_DEG))
            c.setDefaultLocked(False)
        else:
            c.setDefaultLocked(True)
    state = model.initSystem()
    locked0 = {c: cs.get(c).getValue(state) for c in coord_names(model) if c != "knee_angle_r"}
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    state.setTime(0.0)
    manager.initialize(state)
    knee = cs.get("knee_angle_r")
    rows, drift = [], 0.0
    n = int(round(SWING_T / SWING_DT))
    for k in range(n + 1):
        if k > 0:
            state = manager.integrate(k * SWING_DT)
        model.realizeVelocity(state)
        ke = model.calcKineticEnergy(state)
        pe = gravity_pe(model, state)
        rows.append((state.getTime(), knee.getValue(state), knee.getSpeedValue(state), ke, pe))
        drift = max(drift, max(abs(cs.get(c).getValue(state) - v) for c, v in locked0.items()))
    return rows, drift


def fixture_swing():
    runs = {a: swing(a) for a in SWING_ACCURACY}
    (lo, drift_lo), (hi, drift_hi) = runs[SWING_ACCURACY[0]], runs[SWING_ACCURACY[1]]
    dq = max(abs(a[1] - b[1]) for a, b in zip(lo, hi))
    dv = max(abs(a[2] - b[2]) for a, b in zip(lo, hi))
    e0 = hi[0][3] + hi[0][4]
    de = max(abs(x[3] + x[4] - e0) for x in hi)
    qmin, qmax = min(x[1] for x in hi), max(x[1] for x in hi)
    write_csv("gait2392_knee_swing.csv", [
        "gait2392_thelen2003muscle right knee swinging under gravity (0, -9.80665, 0) for "
        f"{SWING_T} s from rest.",
        "Passive here means: every muscle appliesForce=false (no active, passive-fiber or tendon",
        "force), no other force in the file (no ligament, limit or damping force), so gravity",
        "alone acts. Every coordinate except knee_angle_r locked (Coordinate default_locked) at",
        "its default value, except hip_flexion_r locked at "
        f"{SWING_HIP_DEG} deg; the pelvis at its defaults (as --weld-base).",
        f"Initial state: knee_angle_r = {SWING_KNEE0_DEG} deg, speed 0. The knee CustomJoint's",
        "translations follow their SimmSplines of knee_angle_r; the knee range is not enforced",
        f"(not clamped during integration); the swing stays in [{qmin!r}, {qmax!r}] rad.",
        "Integrator: Manager RungeKuttaMerson, accuracy "
        f"{SWING_ACCURACY[1]} (stored); re-run at {SWING_ACCURACY[0]}: max |dq| = {dq!r} rad,",
        f"max |dqdot| = {dv!r} rad/s over the 1 ms samples. Locked coordinates drift by at most "
        f"{max(drift_lo, drift_hi)!r}.",
        "Output every 1 ms (Manager.integrate to each time): knee angle (rad), speed (rad/s),",
        "kinetic energy Model.calcKineticEnergy (J), gravitational potential energy",
        "-sum m_b g . c_b of every body's mass centre in ground (J; zero at ground y = 0).",
        f"Energy (stored run): max |E(t) - E(0)| = {de!r} J.",
    ], ["t", "knee_angle_r", "knee_speed_r", "kinetic_j", "potential_j"],
        [[r(x) for x in row] for row in hi])
    print(f"swing: max|dq| {dq:.3e} rad, max|dqdot| {dv:.3e} rad/s, energy drift {de:.3e} J, "
          f"locked drift {max(drift_lo, drift_hi):.3e}, range [{qmin:.4f}, {qmax:.4f}]")


# ---------------------------------------------------------------------------------------------
# (f) rapid isometric: every coordinate locked, 1 s
# ---------------------------------------------------------------------------------------------
ISO_TAU = 0.040  # s: excitation u(t) = 1 - exp(-t / ISO_TAU)
ISO_ANTAGONIST = 0.05
ISO_T = 1.0
ISO_DT = 0.001
ISO_ACCURACY = (1e-9, 1e-10)
ISO = {
    "arm26": dict(
        coordinate="r_elbow_flex", posture_deg={"r_elbow_flex": 90.0},
        agonists=["BIClong", "BICshort", "BRA"], direction=("flex", "elbow flexion", 1),
        what="elbow flexion at 90 deg (shoulder at its default 0)"),
    # arm26 without the two muscles that wrap over ellipsoids (TRIlong: TRIlonghh, BIClong:
    # BIClonghh), which musclesim refuses (`unimplemented-surface`): the part of arm26 that
    # `import --muscles TRIlat,TRImed,BRA,BICshort` loads, the same experiment.
    "arm26_no_ellipsoid": dict(
        model="arm26", drop=["TRIlong", "BIClong"],
        coordinate="r_elbow_flex", posture_deg={"r_elbow_flex": 90.0},
        agonists=["BICshort", "BRA"], direction=("flex", "elbow flexion", 1),
        what="elbow flexion at 90 deg (shoulder at its default 0), TRIlong and BIClong removed"),
    "gait2392": dict(
        coordinate="knee_angle_r",
        posture_deg={"knee_angle_r": -60.0, "hip_flexion_r": 90.0, "ankle_angle_r": 0.0},
        agonists=["rect_fem_r", "vas_med_r", "vas_int_r", "vas_lat_r"],
        direction=("ext", "knee extension", 1),
        what="right knee extension at 60 deg flexion (knee_angle_r = -60 deg), hip_flexion_r "
             "90 deg, ankle neutral (0)"),
    "leg6dof9musc": dict(
        coordinate="knee_angle_r",
        posture_deg={"knee_angle_r": -60.0, "knee_angle_pat_r": -60.0, "hip_flexion_r": 90.0,
                     "ankle_angle_r": 0.0},
        agonists=["rect_fem_r", "vas_int_r"], direction=("ext", "knee extension", 1),
        what="knee extension at 60 deg flexion (knee_angle_r = -60 deg; the patella coordinate "
             "knee_angle_pat_r at its coupled value, also -60 deg), hip_flexion_r 90 deg, ankle "
             "neutral (0)"),
}
# Every kept muscle that is not an agonist is an antagonist (0.05 u(t)), as musclesim's
# protocols do when a direction lists its `agonists=` (src/protocol/mod.rs `roles`).


def iso_source(key):
    return ISO[key].get("model", key)


def iso_kept(key):
    """The muscles spanning the tested coordinate (right side on gait2392), minus `drop`."""
    spec, src = ISO[key], iso_source(key)
    probe, _ = load(src)
    ms = [probe.getMuscles().get(i) for i in range(probe.getMuscles().getSize())]
    return [m.getName() for m in ms
            if spec["coordinate"] in spanned(probe, src, m)
            and (src != "gait2392" or m.getName().endswith("_r"))
            and m.getName() not in spec.get("drop", [])]


def iso_model(key):
    spec = ISO[key]
    model = osim.Model(os.path.join(SRC, MODELS[iso_source(key)]))
    keep = iso_kept(key)
    fs = model.updForceSet()
    for i in reversed(range(fs.getSize())):
        if fs.get(i).getName() not in keep:
            fs.remove(i)
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        c = cs.get(i)
        if c.getName() in spec["posture_deg"]:
            c.setDefaultValue(math.radians(spec["posture_deg"][c.getName()]))
        c.setDefaultLocked(True)
    ctrl = osim.PrescribedController()
    ctrl.setName("excitations")
    for name in keep:
        if name in spec["agonists"]:
            expr = f"1 - exp(-x / {ISO_TAU})"
        else:
            expr = f"{ISO_ANTAGONIST} * (1 - exp(-x / {ISO_TAU}))"
        ctrl.addActuator(model.getMuscles().get(name))
        ctrl.prescribeControlForActuator(name, osim.ExpressionBasedFunction(expr, ["x"]))
    model.addController(ctrl)
    model.finalizeConnections()
    return model, keep


def iso_run(key, accuracy):
    spec = ISO[key]
    model, names = iso_model(key)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coord = cs.get(spec["coordinate"])
    muscles = [osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(n)) for n in names]
    model.equilibrateMuscles(state)
    # Moment arms on a fresh, unlocked copy of the file at the same posture (constant: nothing
    # moves). Unlocking the locked state instead gives NaN on leg6dof9musc (its coupler).
    probe, pstate = load(iso_source(key))
    set_coupled(probe, pstate, {c: cs.get(c).getValue(state) for c in coord_names(model)})
    arms = [probe.getMuscles().get(n).computeMomentArm(pstate, probe.getCoordinateSet().get(
        spec["coordinate"])) for n in names]
    model.realizeDynamics(state)
    initial = [(m.getName(), m.get_default_activation(), m.getActivation(state),
                m.getFiberLength(state), m.getTendonForce(state), m.getLength(state), a)
               for m, a in zip(muscles, arms)]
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
        for m, f in zip(muscles, forces):
            row += [m.getActivation(s), f]
        rows.append(row)
    return names, initial, rows


def fixture_isometric(key):
    spec = ISO[key]
    (names, initial, rows), (_, _, check) = (iso_run(key, a) for a in ISO_ACCURACY)
    peak = max(abs(r_[1]) for r_ in rows)
    dm = max(abs(a[1] - b[1]) for a, b in zip(rows, check))
    antagonists = [n for n in names if n not in spec["agonists"]]
    dropped = spec.get("drop", [])
    head = [
        f"{MODELS[iso_source(key)]}: rapid isometric {spec['what']}; every coordinate locked "
        "(Coordinate",
        "default_locked) at its default value except " + ", ".join(
            f"{c} = {v} deg" for c, v in spec["posture_deg"].items()) + " (pelvis at its defaults).",
        f"Kept muscles: those spanning {spec['coordinate']} (the others removed from the ForceSet:",
        "with every coordinate locked they cannot affect this moment)"
        + (f"; also removed: {' '.join(dropped)}." if dropped else "."),
        f"Excitation (PrescribedController, ExpressionBasedFunction of t): u(t) = 1 - exp(-t / "
        f"{ISO_TAU}) on the agonists {' '.join(spec['agonists'])};",
        f"{ISO_ANTAGONIST} u(t) on every other kept muscle (antagonists): {' '.join(antagonists)}.",
        f"The same experiment in musclesim's protocol format: {key}_rapid_isometric_protocols.xml.",
        "Muscles: Thelen2003Muscle exactly as in the file (no property changed; the file sets none",
        "of minimum_activation, default_activation, fv_linear_extrap_threshold,",
        "maximum_pennation_angle, so OpenSim 4.6's defaults 0.01, 0.05, 0.95, acos(0.1) apply;",
        "compliant tendon, activation dynamics on).",
        "Initial state: initSystem (activation = default_activation, see the _initial file), then",
        "Model.equilibrateMuscles at t = 0.",
        f"Integrator: Manager RungeKuttaMerson, accuracy {ISO_ACCURACY[0]}, output every "
        f"{ISO_DT} s (Manager.integrate to each time) to {ISO_T} s; re-run at {ISO_ACCURACY[1]}:",
        f"max |d moment| = {dm!r} N m (peak |moment| {peak!r} N m).",
        f"moment_nm = sum_i r_i F_i (N m) over the kept muscles, r_i = computeMomentArm about "
        f"{spec['coordinate']} (m) on a fresh unlocked copy of the file at the same posture",
        "(constant: nothing moves), F_i = getTendonForce (N); positive = increasing "
        f"{spec['coordinate']}.",
    ]
    cols = ["t", "moment_nm"]
    for n in names:
        cols += [f"{n}.activation", f"{n}.tendon_force_n"]
    write_csv(f"{key}_rapid_isometric.csv", head, cols, [[r(x) for x in row] for row in rows])
    write_csv(f"{key}_rapid_isometric_initial.csv", head[:2] + [
        "Per kept muscle at t = 0: default_activation property, activation, fiber length (m),",
        "tendon force (N) after equilibrateMuscles, path length (m), moment arm (m)."],
        ["muscle", "default_activation", "activation", "fiber_length_m", "tendon_force_n",
         "length_m", "moment_arm_m"], [[i[0]] + [r(x) for x in i[1:]] for i in initial])
    write_iso_protocol(key)
    print(f"isometric {key}: peak {peak:.6f} N m, accuracy re-run max diff {dm:.3e} N m")


def write_iso_protocol(key):
    """The fixture's experiment as a musclesim protocol file (README "Protocol file"): every
    independent, non-base coordinate of the kept side held at the fixture's posture (or its
    default), the tested one at its angle, the agonists named, everyone else an antagonist."""
    spec, src = ISO[key], iso_source(key)
    model, _ = load(src)
    cs = model.getCoordinateSet()
    name, label, sign = spec["direction"]
    holds = []
    for c in varied_coords(model, src):
        if c == spec["coordinate"]:
            continue
        deg = spec["posture_deg"].get(c, math.degrees(cs.get(c).getDefaultValue()))
        holds.append(f'  <hold joint="{c}" angle_deg="{deg!r}"/>')
    text = "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- generated by {GENERATOR}:",
        f"     the experiment of {key}_rapid_isometric.csv for `musclesim import` of",
        f"     {MODELS[src]}: {spec['what']}. -->",
        '<musclesim-protocols format="2" muscles="muscles.xml">',
        '  <integrator method="dopri5" rtol="1e-9" atol="1e-11" output_interval="0.001"/>',
        *holds,
        f'  <direction name="{name}" label="{label}" joint="{spec["coordinate"]}" sign="{sign}"',
        f'             agonists="{" ".join(spec["agonists"])}"/>',
        f'  <protocol name="rapid_isometric" kind="rapid_isometric" duration="{ISO_T!r}" '
        'torque="raw">',
        f'    <test direction="{name}" angle_deg="{spec["posture_deg"][spec["coordinate"]]!r}"/>',
        f'    <agonists><filtered_step start="0" tau="{ISO_TAU!r}" amplitude="1"/></agonists>',
        f'    <antagonists><filtered_step start="0" tau="{ISO_TAU!r}" '
        f'amplitude="{ISO_ANTAGONIST!r}"/></antagonists>',
        "  </protocol>",
        "</musclesim-protocols>",
        "",
    ])
    path = os.path.join(OUT, f"{key}_rapid_isometric_protocols.xml")
    with open(path, "w") as f:
        f.write(text)
    print(f"wrote {os.path.relpath(path, ROOT)} ({os.path.getsize(path)} bytes)")


# ---------------------------------------------------------------------------------------------
# path rules: conditional points at their range ends, moving points beyond the coordinate range
# ---------------------------------------------------------------------------------------------
COND_PROBES = (-1.01e-5, -0.99e-5, 0.0, 0.99e-5, 1.01e-5)  # rad beyond (-) or inside (+) an end
MOVING_PROBES = (-0.1, -1e-7, 0.0, 0.05)  # rad beyond (-) or inside (+) each end of the range


def fixture_path_rules(key):
    model, state = load(key)
    cs = model.getCoordinateSet()
    defaults = {c: cs.get(c).getDefaultValue() for c in coord_names(model)}
    crow, mrow = [], []
    for m in kept_muscles(model, key):
        pps = m.getGeometryPath().getPathPointSet()
        for i in range(pps.getSize()):
            cp = osim.ConditionalPathPoint.safeDownCast(pps.get(i))
            mp = osim.MovingPathPoint.safeDownCast(pps.get(i))
            if cp is not None:
                c = cp.getCoordinate().getName()
                lo, hi = cp.get_range(0), cp.get_range(1)
                for end, base, sign in (("min", lo, 1.0), ("max", hi, -1.0)):
                    for d in COND_PROBES:
                        q = dict(defaults)
                        q[c] = base + sign * d
                        set_coupled(model, state, q)
                        cur = m.getGeometryPath().getCurrentPath(state)
                        active = any(cur.get(k).getName() == cp.getName()
                                     for k in range(cur.getSize()))
                        crow.append([m.getName(), cp.getName(), c, r(lo), r(hi), end, r(q[c]),
                                     int(active), r(m.getLength(state))])
            if mp is not None:
                names = {mp.getXCoordinate().getName(), mp.getYCoordinate().getName(),
                         mp.getZCoordinate().getName()}
                if len(names) != 1:
                    raise SystemExit(f"{mp.getName()}: coordinates {names}")
                c = names.pop()
                lo, hi = cs.get(c).getRangeMin(), cs.get(c).getRangeMax()
                for end, base, sign in (("min", lo, 1.0), ("max", hi, -1.0)):
                    for d in MOVING_PROBES:
                        q = dict(defaults)
                        q[c] = base + sign * d
                        set_coupled(model, state, q)
                        loc = mp.getLocation(state)
                        fn = [fn_derivs(f, q[c])[0] for f in
                              (mp.get_x_location(), mp.get_y_location(), mp.get_z_location())]
                        mrow.append([m.getName(), mp.getName(), c, r(lo), r(hi), end, r(q[c])]
                                    + [r(loc.get(k)) for k in range(3)] + [r(x) for x in fn]
                                    + [r(m.getLength(state))])
    set_coupled(model, state, defaults)
    head = [f"{MODELS[key]}" + (" (right side)" if key == "gait2392" else "") + ": every other "
            "coordinate at its default value (base as --weld-base)."]
    write_csv(f"{key}_conditional_points.csv", head + [
        "Every ConditionalPathPoint probed at each end of its range (range_min, range_max: the",
        f"file's, rad) at q = end -+ d, d in {COND_PROBES} rad (negative d = outside the range).",
        "active: 1 when the point is in getCurrentPath. OpenSim 4.6 keeps it active up to 1e-5 rad",
        "outside the range. length_m: Muscle.getLength (m)."],
        ["muscle", "point", "coordinate", "range_min", "range_max", "end", "q", "active",
         "length_m"], crow)
    if mrow:
        write_csv(f"{key}_moving_points.csv", head + [
            "Every MovingPathPoint probed near and beyond each end of its coordinate's range",
            f"(range_min, range_max: the coordinate's, rad) at q = end -+ d, d in {MOVING_PROBES}",
            "rad (negative d = outside). x, y, z: getLocation in the point's body frame (m);",
            "fx, fy, fz: its x/y/z_location functions evaluated at q itself (m). Outside the range",
            "OpenSim 4.6 evaluates them at the clamped coordinate, so x != fx there.",
            "length_m: Muscle.getLength (m)."],
            ["muscle", "point", "coordinate", "range_min", "range_max", "end", "q", "x", "y",
             "z", "fx", "fy", "fz", "length_m"], mrow)


# ---------------------------------------------------------------------------------------------
# muscle parameters as OpenSim 4.6 reads them (file values and its defaults)
# ---------------------------------------------------------------------------------------------
MUSCLE_PROPS = [
    ("max_isometric_force", "N"), ("optimal_fiber_length", "m"), ("tendon_slack_length", "m"),
    ("pennation_angle_at_optimal", "rad"), ("max_contraction_velocity", "optimal fiber lengths/s"),
    ("activation_time_constant", "s"), ("deactivation_time_constant", "s"),
    ("FmaxTendonStrain", "1"), ("FmaxMuscleStrain", "1"), ("KshapeActive", "1"),
    ("KshapePassive", "1"), ("Af", "1"), ("Flen", "1"), ("fv_linear_extrap_threshold", "1"),
    ("maximum_pennation_angle", "rad"), ("minimum_activation", "1"),
    ("default_activation", "1"), ("default_fiber_length", "m"), ("min_control", "1"),
    ("max_control", "1"), ("ignore_tendon_compliance", "bool"),
    ("ignore_activation_dynamics", "bool"),
]


def fixture_muscles(key):
    model, state = load(key)
    rows = []
    for i in range(model.getMuscles().getSize()):
        m = osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(i))
        if m is None:
            raise SystemExit(f"{model.getMuscles().get(i).getName()}: not a Thelen2003Muscle")
        row = [m.getName()]
        for p, _ in MUSCLE_PROPS:
            v = getattr(m, "get_" + p)()
            row.append(str(int(bool(v))) if isinstance(v, bool) else r(v))
        row.append(" ".join(p for p, _ in MUSCLE_PROPS
                            if not m.getPropertyByName(p).getValueIsDefault()))
        rows.append(row)
    write_csv(f"{key}_muscles.csv", [
        f"{MODELS[key]}: every Thelen2003Muscle's properties as OpenSim 4.6 holds them after",
        "loading (Thelen2003Muscle.get_<property>), the file's value or OpenSim's default.",
        "Units: " + ", ".join(f"{p} {u}" for p, u in MUSCLE_PROPS) + "; bools 0/1.",
        "set_in_file: the properties the file writes for that muscle (space-separated); the",
        "others are OpenSim 4.6's defaults."],
        ["muscle"] + [p for p, _ in MUSCLE_PROPS] + ["set_in_file"], rows)


# ---------------------------------------------------------------------------------------------
# scan (prints only): arm26 over the full shoulder range, where the two moment arms depart most
# ---------------------------------------------------------------------------------------------
def scan_arm26(step_deg=2):
    model, state = load("arm26")
    cs = model.getCoordinateSet()
    sh = cs.get("r_shoulder_elev")
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    worst = {}
    lo, hi = round(math.degrees(sh.getRangeMin())), round(math.degrees(sh.getRangeMax()))
    for a in range(lo, hi + 1, step_deg):
        for b in range(0, 131, step_deg):
            q = {"r_shoulder_elev": math.radians(a), "r_elbow_flex": math.radians(b)}
            spans = {m.getName(): ["r_shoulder_elev", "r_elbow_flex"] for m in muscles}
            ma = moment_arms(model, state, muscles, spans, q)
            for (n, c), (os_, fd, fdh) in ma.items():
                if abs(os_ - fd) > worst.get((n, c), (0.0,))[0]:
                    worst[(n, c)] = (abs(os_ - fd), a, b, os_, fd, fdh,
                                     engaged_wraps(model.getMuscles().get(n), state))
    print(f"arm26, shoulder {lo}..{hi} deg x elbow 0..130 deg, {step_deg} deg steps: largest "
          "|computeMomentArm - (-dL/dq)|")
    for (n, c), (d, a, b, os_, fd, fdh, w) in sorted(worst.items()):
        print(f"  {n:9s} {c:16s} {d * 1e3:9.4f} mm at shoulder {a} elbow {b} deg "
              f"(opensim {os_:.6f}, fd {fd:.6f}, |fd - fd_half| {abs(fd - fdh):.1e}; wraps {w})")


ALL = ["grid", "postures", "knee", "range_ends", "dynamics", "swing", "isometric", "rules",
       "muscles"]


def main():
    os.makedirs(OUT, exist_ok=True)
    want = set(sys.argv[1:]) or set(ALL)
    disc = []
    if "grid" in want:
        disc += fixture_grid()
    if "postures" in want:
        for key in MODELS:
            disc += fixture_postures(key)
    if "knee" in want:
        disc += fixture_knee("gait2392")
        disc += fixture_knee("leg6dof9musc")
    if "range_ends" in want:
        fixture_range_ends("gait2392")
    if "dynamics" in want:
        for key in DYN:
            fixture_dynamics(key)
    if "swing" in want:
        fixture_swing()
    if "isometric" in want:
        for key in ISO:
            fixture_isometric(key)
    if "rules" in want:
        for key in ("gait2392", "leg6dof9musc"):
            fixture_path_rules(key)
    if "muscles" in want:
        for key in MODELS:
            fixture_muscles(key)
    if "scan" in want:
        scan_arm26()
    if disc and not {"grid", "postures", "knee"} <= want:
        print("largest |computeMomentArm - (-dL/dq)| (not written: a partial run)")
        for row in disc:
            print("  " + " ".join(str(x) for x in row))
    elif disc:
        write_csv("moment_arm_discrepancy.csv", [
            "Per fixture, muscle and coordinate: the largest |computeMomentArm - (-dL/dq)| (m) over",
            f"the fixture's postures and where it is; the largest |fd(h) - fd(h/2)| (h = {FD_STEP} rad),",
            "the finite-difference error bound."], DISCREPANCY_COLUMNS, disc)


if __name__ == "__main__":
    main()
