#!/usr/bin/env python3
"""Inventory of the OpenSim models in tests/data/opensim_models/, for the .osim importer.

Writes tests/data/opensim/models/INVENTORY.md: per model, the file's Version, gravity, bodies;
every joint with its class, its coordinates (motion type, default, range, clamped, locked) and,
for a CustomJoint, each TransformAxis with its axis, coordinate and function (Constant,
LinearFunction with slope and intercept, SimmSpline with its knot count and range,
MultiplierFunction with its scale and inner function); constraints; the force types; the wrap
objects (class, body, dimensions, quadrant, pose); every muscle's path (fixed, conditional and
moving points, path wraps with range and method) and the coordinates it spans (as
tools/opensim_model_fixtures.py defines it); and the Thelen2003Muscle properties whose value
differs between muscles or from OpenSim 4.6's default.

Usage: /tmp/osim-fix/bin/python tools/opensim_model_report.py   (needs `pip install opensim==4.6`)
Deterministic; reads the files through OpenSim 4.6's own parser.
"""
import os
import re
import sys
from collections import Counter, defaultdict

import opensim as osim

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import opensim_model_fixtures as fx  # noqa: E402  (same loader, spans and conventions)

OUT = os.path.join(fx.OUT, "INVENTORY.md")
MOTION = {1: "rotational", 2: "translational", 3: "coupled"}

# Thelen2003Muscle properties worth listing, with OpenSim 4.6's default when the file is silent.
THELEN_PROPS = [
    "max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle_at_optimal",
    "max_contraction_velocity", "activation_time_constant", "deactivation_time_constant",
    "FmaxTendonStrain", "FmaxMuscleStrain", "KshapeActive", "KshapePassive", "Af", "Flen",
    "fv_linear_extrap_threshold", "maximum_pennation_angle", "minimum_activation",
    "default_activation", "default_fiber_length", "ignore_tendon_compliance",
    "ignore_activation_dynamics", "min_control", "max_control",
]


def g(x):
    return f"{x:.12g}"  # 12 significant digits


def vec3(v):
    return "(" + ", ".join(g(v.get(i)) for i in range(3)) + ")"


def describe_function(f):
    name = f.getConcreteClassName()
    lin = osim.LinearFunction.safeDownCast(f)
    if lin is not None:
        return f"LinearFunction(slope {g(lin.getSlope())}, intercept {g(lin.getIntercept())})"
    con = osim.Constant.safeDownCast(f)
    if con is not None:
        return f"Constant({g(con.getValue())})"
    sp = osim.SimmSpline.safeDownCast(f)
    if sp is not None:
        n = sp.getSize()
        return f"SimmSpline({n} knots, x {g(sp.getX(0))}..{g(sp.getX(n - 1))})"
    mul = osim.MultiplierFunction.safeDownCast(f)
    if mul is not None:
        return f"MultiplierFunction(scale {g(mul.getScale())}, {describe_function(mul.getFunction())})"
    return name


def joint_rows(model):
    rows = []
    js = model.getJointSet()
    for i in range(js.getSize()):
        j = js.get(i)
        coords = []
        for k in range(j.numCoordinates()):
            c = j.get_coordinates(k)
            coords.append(
                f"`{c.getName()}` {MOTION.get(c.getMotionType(), c.getMotionType())}, default "
                f"{g(c.getDefaultValue())}, range [{g(c.getRangeMin())}, {g(c.getRangeMax())}]"
                + (", clamped" if c.getDefaultClamped() else "")
                + (", locked" if c.getDefaultLocked() else ""))
        axes = []
        cj = osim.CustomJoint.safeDownCast(j)
        if cj is not None:
            st = cj.getSpatialTransform()
            for a in range(6):
                ta = st.getTransformAxis(a)
                names = ta.getCoordinateNamesInArray()
                cn = [names.get(k) for k in range(names.getSize())]
                fn = describe_function(ta.getFunction()) if ta.hasFunction() else "none"
                kind = ("rotation" if a < 3 else "translation") + str(a % 3 + 1)
                axes.append(f"{kind} axis {vec3(ta.getAxis())} of {', '.join(cn) or '-'}: {fn}")
        rows.append((j.getName(), j.getConcreteClassName(),
                     fx.parent_body_of(j.getParentFrame()), fx.parent_body_of(j.getChildFrame()),
                     coords, axes))
    return rows


def wrap_objects(model):
    seen = {}
    for i in range(model.getMuscles().getSize()):
        ws = model.getMuscles().get(i).getGeometryPath().getWrapSet()
        for k in range(ws.getSize()):
            wo = ws.get(k).getWrapObject()
            seen[wo.getName()] = wo
    out = []
    for name, wo in sorted(seen.items()):
        cls = wo.getConcreteClassName()
        dims = {
            "WrapCylinder": lambda w: f"radius {g(w.get_radius())}, length {g(w.get_length())}",
            "WrapSphere": lambda w: f"radius {g(w.get_radius())}",
            "WrapEllipsoid": lambda w: f"radii {vec3(w.get_dimensions())}",
            "WrapTorus": lambda w: f"inner {g(w.get_inner_radius())}, outer {g(w.get_outer_radius())}",
        }
        down = getattr(osim, cls).safeDownCast(wo)
        d = dims[cls](down) if cls in dims else "(unknown class)"
        out.append(f"| `{name}` | {cls} | {fx.parent_body_of(wo.getFrame())} | {d} | "
                   f"{wo.get_quadrant()} | {vec3(wo.get_translation())} | "
                   f"{vec3(wo.get_xyz_body_rotation())} | {wo.get_active()} |")
    return out


def muscle_rows(model, key):
    out = []
    cs_names = fx.coord_names(model)
    for i in range(model.getMuscles().getSize()):
        m = model.getMuscles().get(i)
        gp = m.getGeometryPath()
        pps = gp.getPathPointSet()
        pts = []
        for k in range(pps.getSize()):
            p = pps.get(k)
            body = fx.parent_body_of(p.getParentFrame())
            cp = osim.ConditionalPathPoint.safeDownCast(p)
            mp = osim.MovingPathPoint.safeDownCast(p)
            if cp is not None:
                pts.append(f"C({body}; {cp.getCoordinate().getName()} in "
                           f"[{g(cp.get_range(0))}, {g(cp.get_range(1))}])")
            elif mp is not None:
                fs = [describe_function(f) for f in
                      (mp.get_x_location(), mp.get_y_location(), mp.get_z_location())]
                cn = {mp.getXCoordinate().getName(), mp.getYCoordinate().getName(),
                      mp.getZCoordinate().getName()}
                kinds = sorted(set(re.sub(r"\(.*", "", f) for f in fs))
                pts.append(f"M({body}; {', '.join(sorted(cn))}; {'/'.join(kinds)})")
            else:
                pts.append(body)
        ws = gp.getWrapSet()
        wraps = []
        for k in range(ws.getSize()):
            pw = ws.get(k)
            rng = "" if pw.getStartPoint() < 0 and pw.getEndPoint() < 0 else \
                f" points {pw.getStartPoint()}..{pw.getEndPoint()}"
            wraps.append(f"{pw.getWrapObject().getName()} ({pw.get_method()}{rng})")
        spans = fx.spanned(model, key, m)
        out.append(f"| `{m.getName()}` | {m.getConcreteClassName()} | {' -> '.join(pts)} | "
                   f"{'; '.join(wraps) or '-'} | {', '.join(spans)} |")
        assert all(s in cs_names for s in spans)
    return out


def thelen_properties(model):
    values = defaultdict(Counter)
    n = model.getMuscles().getSize()
    explicit = defaultdict(int)
    for i in range(n):
        m = model.getMuscles().get(i)
        for p in THELEN_PROPS:
            if not m.hasProperty(p):
                continue
            prop = m.getPropertyByName(p)
            values[p][prop.toString()] += 1
            if not prop.getValueIsDefault():
                explicit[p] += 1
    rows = []
    for p in THELEN_PROPS:
        c = values.get(p)
        if not c:
            continue
        if len(c) > 4:
            nums = sorted(float(v) for v in c)
            shown = f"{len(c)} distinct values, {g(nums[0])}..{g(nums[-1])}"
        else:
            shown = ", ".join(f"{v} (x{k})" for v, k in sorted(c.items()))
        rows.append(f"| {p} | {explicit[p]} of {n} | {shown} |")
    return rows


def report(key):
    model, state = fx.load(key)
    path = os.path.join(fx.SRC, fx.MODELS[key])
    text = open(path, encoding="utf-8").read()
    version = re.search(r'<OpenSimDocument Version="(\d+)"', text).group(1)
    lines = [f"## {fx.MODELS[key]}", ""]
    lines.append(f"File Version {version} (OpenSim 4.6 updates it on load); gravity "
                 f"{vec3(model.getGravity())} m/s^2; {model.getBodySet().getSize()} bodies, "
                 f"{model.getJointSet().getSize()} joints, {model.getNumCoordinates()} "
                 f"coordinates, {model.getMuscles().getSize()} muscles.")
    lines.append("")
    bs = model.getBodySet()
    lines.append("Bodies (mass kg): " + ", ".join(
        f"{bs.get(i).getName()} {g(bs.get(i).getMass())}" for i in range(bs.getSize())) + ".")
    lines += ["", "### Joints", ""]
    for name, cls, parent, child, coords, axes in joint_rows(model):
        lines.append(f"- `{name}` {cls}, {parent} -> {child}"
                     + (": " + "; ".join(coords) if coords else " (no coordinate)"))
        for a in axes:
            lines.append(f"  - {a}")
    lines += ["", "### Constraints", ""]
    cs = model.getConstraintSet()
    if cs.getSize() == 0:
        lines.append("None.")
    for i in range(cs.getSize()):
        c = cs.get(i)
        cc = osim.CoordinateCouplerConstraint.safeDownCast(c)
        if cc is not None:
            ind = cc.getIndependentCoordinateNames()
            lines.append(
                f"- `{c.getName()}` CoordinateCouplerConstraint: `{cc.getDependentCoordinateName()}`"
                f" = {cc.getPropertyByName('scale_factor').toString()} x "
                f"{describe_function(cc.getFunction())} of "
                f"{', '.join(ind.get(k) for k in range(ind.getSize()))}")
        else:
            lines.append(f"- `{c.getName()}` {c.getConcreteClassName()}")
    lines += ["", "### Forces", ""]
    fs = model.getForceSet()
    kinds = Counter(fs.get(i).getConcreteClassName() for i in range(fs.getSize()))
    lines.append(", ".join(f"{k} x{v}" for k, v in sorted(kinds.items())) + "; no other force "
                 "(no ligament, CoordinateLimitForce, spring or actuator)."
                 if set(kinds) == {"Thelen2003Muscle"} else str(dict(kinds)))
    lines += ["", "### Wrap objects", ""]
    wo = wrap_objects(model)
    if wo:
        lines += ["| name | class | body | dimensions (m) | quadrant | translation (m) | "
                  "xyz body rotation (rad) | active |", "|---|---|---|---|---|---|---|---|"] + wo
    else:
        lines.append("None.")
    lines += ["", "### Muscles", "",
              "Path: bodies of the points in order; C(...) a ConditionalPathPoint (coordinate "
              "range, rad), M(...) a MovingPathPoint (its coordinates; its x/y/z functions' "
              "classes). Wraps: wrap object (method, point range when set). Spans: as in "
              "tools/opensim_model_fixtures.py (base coordinates excluded).", "",
              "| muscle | class | path | wraps | spans |", "|---|---|---|---|---|"]
    lines += muscle_rows(model, key)
    lines += ["", "### Thelen2003Muscle properties", "",
              "Set in the file: how many muscles write the property (the rest take OpenSim 4.6's "
              "default); values: as OpenSim prints them after loading.", "",
              "| property | set in the file | values |", "|---|---|---|"]
    lines += thelen_properties(model)
    lines.append("")
    return lines


def main():
    lines = ["# What the shared OpenSim models contain", "",
             f"Generated by `tools/opensim_model_report.py` with OpenSim {osim.__version__} "
             "from tests/data/opensim_models/ (CC BY 3.0, credits in its README). Units SI, "
             "angles rad. For the `.osim` importer and the geometry work: every joint, "
             "function, constraint, force, wrap object and path element of the three files.", ""]
    for key in fx.MODELS:
        lines += report(key)
    with open(OUT, "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {os.path.relpath(OUT, fx.ROOT)} ({os.path.getsize(OUT)} bytes)")


if __name__ == "__main__":
    main()
