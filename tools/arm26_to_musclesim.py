#!/usr/bin/env python3
"""arm26.osim written into musclesim's formats (URDF + muscle file format 2), for the wrapping
tests, until `musclesim import` exists.

Reads tests/data/opensim_models/arm26.osim (CC BY 3.0, credits in that folder's README) with the
standard library only and writes tests/data/opensim_models/arm26/{arm26.urdf,muscles.xml} and
muscles_cylinders.xml (the same without the path wraps over ellipsoids, which musclesim does
not wrap over yet):

- Bodies, WeldJoint `offset` and the two CustomJoints, each a single rotation about its
  rotation1 axis (every other rotation and translation of both joints is Constant(0), and
  every offset frame has zero orientation, as INVENTORY.md lists): URDF revolute joints named
  after the OpenSim coordinates (r_shoulder_elev, r_elbow_flex), with their ranges. The root
  link is `ground`; gravity is OpenSim's (0, -9.8066, 0).
- Inertias about the mass centre, in the body frame (OpenSim's Ixx Iyy Izz Ixy Ixz Iyz).
- Wrap objects: OpenSim's `xyz_body_rotation` is body-fixed X-Y-Z, R = Rx(a) Ry(b) Rz(c);
  URDF's rpy is fixed-axis, R = Rz(yaw) Ry(pitch) Rx(roll). The rpy written is the one whose
  R equals OpenSim's (pitch = asin(-R20), roll = atan2(R21, R22), yaw = atan2(R10, R00);
  tests/it/arm26.rs checks it against OpenSim's own matrix in arm26_wrap_objects.csv).
- Muscles: path points in order, path wraps in PathWrapSet order (range -1 -1 = the whole
  path; method written for ellipsoids only), Table-2-like parameters from the Thelen2003Muscle
  properties (tendon slack as a length, pennation in degrees); eps0_tendon = FmaxTendonStrain,
  eps0_muscle = FmaxMuscleStrain, gamma = KshapeActive, k_pe = KshapePassive, a_f = Af,
  flen = Flen; the toe region (f_toe, k_toe) keeps musclesim's defaults (OpenSim's Thelen
  tendon has the same constants). Only the geometry is compared with OpenSim by the tests.

Usage: python3 tools/arm26_to_musclesim.py   (deterministic; floats as Python repr)
"""

import math
import os
import xml.etree.ElementTree as ET

ROOT = os.path.join(os.path.dirname(__file__), "..")
SRC = os.path.join(ROOT, "tests/data/opensim_models/arm26.osim")
OUT = os.path.join(ROOT, "tests/data/opensim_models/arm26")


def nums(text):
    return [float(t) for t in text.split()]


def vec(v):
    return " ".join(repr(float(x)) for x in v)


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def body_xyz_to_rpy(a, b, c):
    """OpenSim's body-fixed X-Y-Z angles -> URDF fixed-axis roll, pitch, yaw (same R)."""
    r = mul(mul(rot_x(a), rot_y(b)), rot_z(c))
    pitch = math.asin(max(-1.0, min(1.0, -r[2][0])))
    roll = math.atan2(r[2][1], r[2][2])
    yaw = math.atan2(r[1][0], r[0][0])
    return roll, pitch, yaw


def text(el, tag):
    x = el.find(tag)
    return None if x is None else x.text.strip()


def bodies(model):
    out = {}
    for b in model.find("BodySet/objects"):
        out[b.get("name")] = {
            "mass": float(text(b, "mass")),
            "com": nums(text(b, "mass_center")),
            "inertia": nums(text(b, "inertia")),
            "wraps": list(b.find("WrapObjectSet/objects") or []),
        }
    return out


def frame_translation(joint, name):
    for f in joint.find("frames"):
        if f.get("name") == name:
            assert nums(text(f, "orientation")) == [0.0, 0.0, 0.0], name
            return nums(text(f, "translation")), text(f, "socket_parent").split("/")[-1]
    raise KeyError(name)


def joints(model):
    out = []
    for j in model.find("JointSet/objects"):
        parent, pbody = frame_translation(j, text(j, "socket_parent_frame"))
        child, cbody = frame_translation(j, text(j, "socket_child_frame"))
        assert child == [0.0, 0.0, 0.0], j.get("name")
        if j.tag == "WeldJoint":
            out.append(("fixed", j.get("name"), pbody, cbody, parent, None, None))
            continue
        coord = j.find("coordinates/Coordinate")
        rng = nums(text(coord, "range"))
        axis = None
        for t in j.find("SpatialTransform"):
            if t.get("name") == "rotation1":
                axis = nums(text(t, "axis"))
        out.append(("revolute", coord.get("name"), pbody, cbody, parent, axis, rng))
    return out


def urdf(model):
    bs = bodies(model)
    lines = [
        '<?xml version="1.0"?>',
        "<!-- arm26.osim (OpenSim 4.6 model, CC BY 3.0: tests/data/opensim_models/README.md) written",
        "     into URDF by tools/arm26_to_musclesim.py, a translation until `musclesim import`",
        "     exists. Joints are named after OpenSim's coordinates. -->",
        '<robot name="arm26">',
        '  <link name="ground"/>',
    ]
    for name, b in bs.items():
        if b["mass"] == 0:
            lines.append(f'  <link name="{name}"/>')
            continue
        ixx, iyy, izz, ixy, ixz, iyz = b["inertia"]
        lines += [
            f'  <link name="{name}">',
            "    <inertial>",
            f'      <origin xyz="{vec(b["com"])}" rpy="0 0 0"/>',
            f'      <mass value="{b["mass"]!r}"/>',
            f'      <inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" iyz="{iyz!r}" izz="{izz!r}"/>',
            "    </inertial>",
            "  </link>",
        ]
    for kind, name, parent, child, xyz, axis, rng in joints(model):
        lines += [
            f'  <joint name="{name}" type="{kind}">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>',
            f'    <origin xyz="{vec(xyz)}" rpy="0 0 0"/>',
        ]
        if axis is not None:
            lines.append(f'    <axis xyz="{vec(axis)}"/>')
            lines.append(
                f'    <limit lower="{rng[0]!r}" upper="{rng[1]!r}" effort="1000" velocity="20"/>'
            )
        lines.append("  </joint>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def surfaces(model):
    out, kinds = [], {}
    for body, b in bodies(model).items():
        for w in b["wraps"]:
            name = w.get("name")
            rpy = body_xyz_to_rpy(*nums(text(w, "xyz_body_rotation")))
            place = (
                f'name="{name}" link="{body}" xyz="{vec(nums(text(w, "translation")))}" '
                f'rpy="{vec(rpy)}" quadrant="{text(w, "quadrant")}"'
            )
            if w.tag == "WrapCylinder":
                dims = f'radius="{float(text(w, "radius"))!r}" length="{float(text(w, "length"))!r}"'
                out.append(f"  <wrap_cylinder {place} {dims}/>")
            elif w.tag == "WrapEllipsoid":
                out.append(f'  <wrap_ellipsoid {place} radii="{vec(nums(text(w, "dimensions")))}"/>')
            else:
                raise ValueError(f"{w.tag} not translated")
            kinds[name] = w.tag
    return out, kinds


def muscles(model, kinds, ellipsoids):
    out = []
    for m in model.find("ForceSet/objects"):
        assert m.tag == "Thelen2003Muscle", m.tag
        f = lambda tag: float(text(m, tag))
        out.append(
            f'  <muscle name="{m.get("name")}" f0="{f("max_isometric_force")!r}" '
            f'l0="{f("optimal_fiber_length")!r}" tendon_slack="{f("tendon_slack_length")!r}" '
            f'pennation_deg="{math.degrees(f("pennation_angle_at_optimal"))!r}" '
            f'vmax="{f("max_contraction_velocity")!r}" tau_act="{f("activation_time_constant")!r}" '
            f'tau_deact="{f("deactivation_time_constant")!r}" eps0_tendon="{f("FmaxTendonStrain")!r}" '
            f'eps0_muscle="{f("FmaxMuscleStrain")!r}" gamma="{f("KshapeActive")!r}" '
            f'k_pe="{f("KshapePassive")!r}" a_f="{f("Af")!r}" flen="{f("Flen")!r}">'
        )
        path = m.find("GeometryPath")
        for p in path.find("PathPointSet/objects"):
            assert p.tag == "PathPoint", p.tag
            link = text(p, "socket_parent_frame").split("/")[-1]
            out.append(f'    <point link="{link}" xyz="{vec(nums(text(p, "location")))}"/>')
        for w in path.find("PathWrapSet/objects") or []:
            obj = text(w, "wrap_object")
            attrs = f'surface="{obj}"'
            a, b = (int(x) for x in text(w, "range").split())
            if a >= 1 or b >= 1:
                attrs += f' range="{a} {b}"'
            if kinds[obj] == "WrapEllipsoid":
                if not ellipsoids:
                    continue
                attrs += f' method="{text(w, "method")}"'
            out.append(f"    <wrap {attrs}/>")
        out.append("  </muscle>")
    return out


def muscle_file(model, ellipsoids):
    surf, kinds = surfaces(model)
    g = nums(text(model, "gravity"))
    note = (
        []
        if ellipsoids
        else [
            "<!-- This copy leaves out the path wraps over the ellipsoids (TRIlonghh on TRIlong,",
            "     BIClonghh on BIClong), which musclesim does not wrap over yet. -->",
        ]
    )
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<!-- arm26.osim (OpenSim 4.6 model, CC BY 3.0: tests/data/opensim_models/README.md) written",
        "     into musclesim's muscle file format 2 by tools/arm26_to_musclesim.py: a translation",
        "     until `musclesim import` exists. Wrap frames: OpenSim's body-fixed xyz_body_rotation",
        "     converted to URDF fixed-axis rpy (same rotation). Parameters from the",
        "     Thelen2003Muscle properties; only the geometry is compared with OpenSim. -->",
        *note,
        '<musclesim-model format="2" name="arm26" urdf="arm26.urdf">',
        f'  <gravity xyz="{vec(g)}"/>',
        '  <settings tendon_model="compliant"/>',
        '  <defaults f_toe="0.33" k_toe="3"/>',
    ]
    body = muscles(model, kinds, ellipsoids)
    return "\n".join(lines + surf + body + ["</musclesim-model>"]) + "\n"


def main():
    model = ET.parse(SRC).getroot().find("Model")
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "arm26.urdf"), "w") as f:
        f.write(urdf(model))
    with open(os.path.join(OUT, "muscles.xml"), "w") as f:
        f.write(muscle_file(model, True))
    with open(os.path.join(OUT, "muscles_cylinders.xml"), "w") as f:
        f.write(muscle_file(model, False))


if __name__ == "__main__":
    main()
