#!/usr/bin/env python3
"""gait2392's right leg with the pelvis welded, translated into musclesim's formats (issue 13 §3).

A translation of tests/data/opensim_models/gait2392_thelen2003muscle.osim until `musclesim
import` exists: plain Python (xml.etree, numpy), OpenSim is not needed. Run by hand:
`python3 tools/gait2392_leg.py`; writes tests/data/opensim_models/gait2392_leg/gait2392_leg.urdf
and gait2392_leg.xml (the couplings; no muscles).

Each CustomJoint (parent offset frame P_f on the parent body, child offset frame C_f on the
child) moves its child as X_PC = X_P,Pf * T(q) * R(q) * inv(X_C,Cf): OpenSim's SpatialTransform
(Simbody's FunctionBased mobilizer) translates along translation1..3 (axes in P_f) and then
rotates about rotation1..3 in order, each axis in the frame the previous rotations left (a
body-fixed sequence). As URDF joints: one joint per transform axis that moves, translations
first, joined by massless helper links (`<joint>_after_<axis name>`; FORMATS.md "Mass-less helper
links"); an axis whose function is its own coordinate (LinearFunction 1 0) is that coordinate's
joint; an axis driven by another function is a dependent joint `<joint>_<axis name>`, coupled
to its coordinate in the muscle file with the same function; constant axes of value 0 are
dropped (gait2392 has no other constants). The pelvis joint (ground_pelvis) is welded at its
coordinates' default values. Offsets' orientations are OpenSim's body-fixed x-y-z sequence,
written as URDF rpy (fixed-axis, R = Rz(yaw) Ry(pitch) Rx(roll)) of the same matrix.
"""
import pathlib
import xml.etree.ElementTree as ET

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
OSIM = ROOT / "tests/data/opensim_models/gait2392_thelen2003muscle.osim"
OUT = ROOT / "tests/data/opensim_models/gait2392_leg"
JOINTS = ["ground_pelvis", "hip_r", "knee_r", "ankle_r", "subtalar_r", "mtp_r"]


def vec(text):
    return np.array([float(x) for x in text.split()])


def rot(axis, angle):
    a = axis / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def body_fixed_xyz(o):
    """OpenSim's orientation: body-fixed x-y-z = Rx(a) Ry(b) Rz(c)."""
    e = np.eye(3)
    return rot(e[0], o[0]) @ rot(e[1], o[1]) @ rot(e[2], o[2])


def urdf_rpy(r):
    """Roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = np.arcsin(-max(-1.0, min(1.0, r[2, 0])))
    roll = np.arctan2(r[2, 1], r[2, 2])
    yaw = np.arctan2(r[1, 0], r[0, 0])
    return roll, pitch, yaw


def fmt(xs):
    return " ".join(repr(float(x)) for x in xs)


def origin(p, r):
    return f'<origin xyz="{fmt(p)}" rpy="{fmt(urdf_rpy(r))}"/>'


def function_xml(f):
    """The muscle-file function element of an OpenSim function element."""
    tag = f.tag
    if tag == "SimmSpline":
        return f'<simm_spline x="{fmt(vec(f.find("x").text))}" y="{fmt(vec(f.find("y").text))}"/>'
    if tag == "LinearFunction":
        s, i = vec(f.find("coefficients").text)
        return f'<linear slope="{s!r}" intercept="{i!r}"/>'
    if tag == "Constant":
        return f'<constant value="{float(f.find("value").text)!r}"/>'
    raise ValueError(f"function {tag} not translated")


def is_identity(f, coordinate, own):
    return (
        f.tag == "LinearFunction"
        and list(vec(f.find("coefficients").text)) == [1.0, 0.0]
        and coordinate == own
    )


def offset_frames(joint):
    frames = {}
    for f in joint.find("frames"):
        frames[f.get("name")] = (
            f.find("socket_parent").text.split("/")[-1],
            vec(f.find("translation").text),
            body_fixed_xyz(vec(f.find("orientation").text)),
        )
    return frames


def transform_axes(joint):
    axes = []
    for ta in joint.find("SpatialTransform"):
        coord = (ta.find("coordinates").text or "").strip()
        func = next(c for c in ta if c.tag not in ("coordinates", "axis"))
        axes.append((ta.get("name"), vec(ta.find("axis").text), coord, func))
    return axes


def pose_at_defaults(joint, defaults):
    """X_Pf,Cf of a joint at its coordinates' default values (for the welded pelvis)."""
    p = np.zeros(3)
    r = np.eye(3)
    for name, axis, coord, func in transform_axes(joint):
        if func.tag == "Constant":
            value = float(func.find("value").text)
        else:
            s, i = vec(func.find("coefficients").text)
            value = s * defaults[coord] + i
        if name.startswith("translation"):
            p = p + axis * value
        else:
            r = r @ rot(axis, value)
    return p, r


def main():
    tree = ET.parse(OSIM)
    model = tree.getroot().find("Model")
    bodies = {b.get("name"): b for b in model.find("BodySet/objects")}
    joints = {j.get("name"): j for j in model.find("JointSet/objects")}
    defaults = {}
    for j in joints.values():
        for c in j.find("coordinates"):
            defaults[c.get("name")] = float(c.find("default_value").text)
    links = ['  <link name="ground"/>']
    urdf_joints = []
    couplings = []
    for b in ["pelvis", "femur_r", "tibia_r", "talus_r", "calcn_r", "toes_r"]:
        body = bodies[b]
        m = float(body.find("mass").text)
        c = vec(body.find("mass_center").text)
        ixx, iyy, izz, ixy, ixz, iyz = (float(x) for x in vec(body.find("inertia").text))
        links.append(
            f'  <link name="{b}">\n    <inertial>\n      <origin xyz="{fmt(c)}" rpy="0 0 0"/>\n'
            f'      <mass value="{m!r}"/>\n'
            f'      <inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" iyz="{iyz!r}" izz="{izz!r}"/>\n'
            "    </inertial>\n  </link>"
        )
    for jn in JOINTS:
        joint = joints[jn]
        frames = offset_frames(joint)
        parent, pp, pr = frames[joint.find("socket_parent_frame").text]
        child, cp, cr = frames[joint.find("socket_child_frame").text]
        # inv(X_C,Cf): the fixed transform from the child offset frame to the child body.
        inv_r = cr.T
        inv_p = -cr.T @ cp
        if jn == "ground_pelvis":
            p, r = pose_at_defaults(joint, defaults)
            total_r = pr @ r @ inv_r
            total_p = pp + pr @ (p + r @ inv_p)
            urdf_joints.append(
                f'  <joint name="{jn}" type="fixed">\n    <parent link="{parent}"/>\n'
                f'    <child link="{child}"/>\n    {origin(total_p, total_r)}\n  </joint>'
            )
            continue
        moving = [
            a for a in transform_axes(joint)
            if not (a[3].tag == "Constant" and float(a[3].find("value").text) == 0.0)
        ]
        moving.sort(key=lambda a: (not a[0].startswith("translation"), a[0]))
        own = {c.get("name") for c in joint.find("coordinates")}
        at = parent
        placement = (pp, pr)
        for k, (name, axis, coord, func) in enumerate(moving):
            last = k == len(moving) - 1 and np.allclose(inv_p, 0) and np.allclose(inv_r, np.eye(3))
            link = child if last else f"{jn}_after_{name}"
            if not last:
                links.append(f'  <link name="{link}"/>')
            if func.tag == "Constant":
                raise ValueError(f"{jn}.{name}: a non-zero constant is not translated")
            identity = coord in own and is_identity(func, coord, coord)
            jname = coord if identity else f"{jn}_{name}"
            kind = "prismatic" if name.startswith("translation") else "revolute"
            urdf_joints.append(
                f'  <joint name="{jname}" type="{kind}">\n    <parent link="{at}"/>\n'
                f'    <child link="{link}"/>\n    {origin(*placement)}\n'
                f'    <axis xyz="{fmt(axis / np.linalg.norm(axis))}"/>\n'
                + (
                    ""
                    if identity
                    else '    <limit lower="-1" upper="1" effort="0" velocity="0"/>\n'
                )
                + "  </joint>"
            )
            if identity:
                lo, hi = vec(next(c for c in joint.find("coordinates") if c.get("name") == coord)
                             .find("range").text)
                urdf_joints[-1] = urdf_joints[-1].replace(
                    "  </joint>",
                    f'    <limit lower="{float(lo)!r}" upper="{float(hi)!r}" effort="0" velocity="0"/>\n  </joint>',
                )
            else:
                scale = np.linalg.norm(axis)
                if scale != 1.0:
                    raise ValueError(f"{jn}.{name}: a coupled axis of norm {scale}")
                couplings.append((jname, coord, function_xml(func)))
            at = link
            placement = (np.zeros(3), np.eye(3))
        if at != child:
            urdf_joints.append(
                f'  <joint name="{jn}_child_offset" type="fixed">\n    <parent link="{at}"/>\n'
                f'    <child link="{child}"/>\n    {origin(inv_p, inv_r)}\n  </joint>'
            )
    OUT.mkdir(exist_ok=True)
    head = (
        "<!-- gait2392's right leg (tests/data/opensim_models/gait2392_thelen2003muscle.osim, CC BY 3.0,\n"
        "     credits in tests/data/opensim_models/README.md) with the pelvis welded at its default pose:\n"
        "     a translation by tools/gait2392_leg.py until `musclesim import` exists. Massless links\n"
        "     `<joint>_after_<axis>` carry the CustomJoints' successive axes (translations, then rotations). -->\n"
    )
    (OUT / "gait2392_leg.urdf").write_text(
        '<?xml version="1.0"?>\n' + head + '<robot name="gait2392_leg">\n'
        + "\n".join(links + urdf_joints) + "\n</robot>\n"
    )
    gravity = vec(model.find("gravity").text)
    body = "\n".join(
        f'  <coupling joint="{j}" coordinate="{c}">\n    {f}\n  </coupling>' for j, c, f in couplings
    )
    (OUT / "gait2392_leg.xml").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n' + head
        + '<musclesim-model format="2" name="gait2392_leg" urdf="gait2392_leg.urdf">\n'
        f'  <gravity xyz="{fmt(gravity)}"/>\n' + body + "\n</musclesim-model>\n"
    )
    print(len(urdf_joints), "joints,", len(couplings), "couplings")


if __name__ == "__main__":
    main()
