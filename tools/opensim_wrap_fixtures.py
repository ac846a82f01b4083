#!/usr/bin/env python3
"""OpenSim 4.6 wrapping fixtures for musclesim's geometry::wrap module.

For every sample, builds a one-muscle OpenSim model whose two path points and one wrap object
(WrapCylinder or WrapSphere) are all fixed to ground, with the muscle's PathWrap on that object,
and records OpenSim's path length and, when it wraps, its two tangent points (the PathWrapPoints
of GeometryPath.getCurrentPath, in ground). The samples sweep the insertion S round the surface
with the origin P fixed, for several surface poses (translation, xyz_body_rotation) and
quadrants, in the plane perpendicular to the axis and obliquely (P and S at different heights),
and a path passing beyond a cylinder's end.

Writes tests/data/opensim/opensim_wrap_fixtures.csv: one row per sample with the surface,
its dimensions, quadrant, pose, P and S (ground, m), OpenSim's length (m), the number of points
in its current path (2: straight, 4: wrapped) and the tangent points (ground, m; NaN when straight).

Also writes tests/data/opensim/opensim_ellipsoid_fixtures.csv: the same sweeps over a
WrapEllipsoid (three radii: arm26's TRIlonghh shape 35 x 20 x 20 mm, a triaxial 30 x 20 x 15 mm
and a sphere-shaped 25 mm) in two poses, quadrants `all`, `z` and `-y`, with the PathWrap's
method `hybrid` (every case) and `midpoint` and `axial` (the triaxial shape), plus an insertion
inside the ellipsoid; columns as above with the three radii and the method.

Usage: python3 tools/opensim_wrap_fixtures.py   (needs `pip install opensim==4.6`)
"""
import csv
import math
import os

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "data", "opensim", "opensim_wrap_fixtures.csv")


def v3(a):
    return osim.Vec3(a[0], a[1], a[2])


def rot(rpy):
    """Rx(a) Ry(b) Rz(c): OpenSim's xyz_body_rotation (body-fixed X, then Y, then Z)."""
    a, b, c = rpy
    rx = [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]]
    ry = [[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]]
    rz = [[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]]
    mul = lambda m, n: [[sum(m[i][k] * n[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return mul(mul(rx, ry), rz)


def to_ground(pose, local):
    xyz, rpy = pose
    r = rot(rpy)
    return [xyz[i] + sum(r[i][k] * local[k] for k in range(3)) for i in range(3)]


def opensim_sample(surface, dims, quadrant, pose, p, s, method="hybrid"):
    model = osim.Model()
    ground = model.getGround()
    if surface == "ellipsoid":
        w = osim.WrapEllipsoid()
        w.set_dimensions(v3(dims))
    elif surface == "cylinder":
        w = osim.WrapCylinder()
        w.set_radius(dims[0])
        w.set_length(dims[1])
    else:
        w = osim.WrapSphere()
        w.set_radius(dims[0])
    w.setName("surface")
    w.set_quadrant(quadrant)
    w.set_translation(v3(pose[0]))
    w.set_xyz_body_rotation(v3(pose[1]))
    ground.addWrapObject(w)
    m = osim.Thelen2003Muscle("m", 1000.0, 0.1, 0.1, 0.0)
    m.addNewPathPoint("origin", ground, v3(p))
    m.addNewPathPoint("insertion", ground, v3(s))
    m.updGeometryPath().addPathWrap(w)
    if surface == "ellipsoid":
        m.updGeometryPath().updWrapSet().get(0).setMethod(method_code(method))
    model.addForce(m)
    state = model.initSystem()
    model.realizePosition(state)
    length = m.getLength(state)
    path = m.getGeometryPath().getCurrentPath(state)
    pts = [path.get(i).getLocationInGround(state) for i in range(path.getSize())]
    t1 = [pts[1][k] for k in range(3)] if len(pts) == 4 else [math.nan] * 3
    t2 = [pts[2][k] for k in range(3)] if len(pts) == 4 else [math.nan] * 3
    return length, len(pts), t1, t2


def method_code(method):
    """PathWrap::WrapMethod: hybrid = 0, midpoint = 1, axial = 2 (PathWrap.h)."""
    return {"hybrid": 0, "midpoint": 1, "axial": 2}[method]


def ellipsoid_rows(poses):
    """(radii, quadrant, method, pose name, pose, sweep, P, S) in ground."""
    shapes = [(0.035, 0.02, 0.02), (0.03, 0.02, 0.015), (0.025, 0.025, 0.025)]
    rows = []
    for radii in shapes:
        methods = ["hybrid", "midpoint", "axial"] if radii == shapes[1] else ["hybrid"]
        for method in methods:
            for pose_name, pose in poses:
                for quadrant in ["all", "z", "-y"]:
                    for sweep in ("planar", "oblique"):
                        pz, sz = (0.0, 0.0) if sweep == "planar" else (-0.015, 0.025)
                        p_local = (0.004, 0.06, pz)
                        for i in range(20):
                            a = math.radians(-90.0 + 360.0 * (i + 0.5) / 20)
                            s_local = (0.05 * math.cos(a), 0.05 * math.sin(a), sz)
                            rows.append((radii, quadrant, method, pose_name, pose, sweep,
                                         to_ground(pose, p_local), to_ground(pose, s_local)))
    # An insertion inside the ellipsoid: OpenSim leaves the segment straight.
    rows.append((shapes[0], "all", "hybrid", "identity", poses[0][1], "inside",
                 [0.004, 0.06, 0.0], [0.01, -0.005, 0.0]))
    return rows


def write_ellipsoids(poses):
    out = os.path.join(os.path.dirname(OUT), "opensim_ellipsoid_fixtures.csv")
    with open(out, "w", newline="") as f:
        f.write("# OpenSim %s ellipsoid wrapping, generated by tools/opensim_wrap_fixtures.py\n"
                % osim.GetVersion())
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["ax", "ay", "az", "quadrant", "method", "pose", "tx", "ty", "tz", "rx", "ry",
                    "rz", "sweep", "px", "py", "pz", "sx", "sy", "sz", "opensim_length", "points",
                    "t1x", "t1y", "t1z", "t2x", "t2y", "t2z"])
        for radii, quadrant, method, pose_name, pose, sweep, p, s in ellipsoid_rows(poses):
            length, n, t1, t2 = opensim_sample("ellipsoid", radii, quadrant, pose, p, s, method)
            w.writerow([repr(x) for x in radii] + [quadrant, method, pose_name]
                       + [repr(x) for x in pose[0]] + [repr(x) for x in pose[1]] + [sweep]
                       + [repr(x) for x in p] + [repr(x) for x in s] + [repr(length), n]
                       + [repr(x) for x in t1] + [repr(x) for x in t2])


def main():
    poses = [
        ("identity", ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))),
        ("tilted", ((0.012, -0.021, 0.007), (0.3, -0.2, 0.5))),
    ]
    surfaces = [("cylinder", (0.03, 0.2)), ("sphere", (0.03,))]
    quadrants = ["all", "x", "-y"]
    rows = []
    for surface, dims in surfaces:
        for pose_name, pose in poses:
            for quadrant in quadrants:
                for sweep in ("planar", "oblique"):
                    # P fixed at 6 cm on +y; S on a circle of radius 5 cm, angle swept from
                    # -90 to 270 degrees (30 samples), at the same height (planar) or 4 cm
                    # higher along the axis (oblique), all in the surface frame.
                    pz, sz = (0.0, 0.0) if sweep == "planar" else (-0.015, 0.025)
                    p_local = (0.004, 0.06, pz)
                    for i in range(30):
                        a = math.radians(-90.0 + 360.0 * (i + 0.5) / 30)
                        s_local = (0.05 * math.cos(a), 0.05 * math.sin(a), sz)
                        rows.append((surface, dims, quadrant, pose_name, pose, sweep,
                                     to_ground(pose, p_local), to_ground(pose, s_local)))
    # Beyond the cylinder's end: a path crossing the axis at heights swept past length/2.
    for i in range(13):
        z = 0.07 + 0.005 * i
        rows.append(("cylinder", (0.03, 0.2), "all", "identity", poses[0][1], "end",
                     [0.05, 0.04, z - 0.03], [-0.05, 0.04, z + 0.03]))
    with open(OUT, "w", newline="") as f:
        f.write("# OpenSim %s wrapping, generated by tools/opensim_wrap_fixtures.py\n" % osim.GetVersion())
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["surface", "radius", "length", "quadrant", "pose", "tx", "ty", "tz", "rx", "ry", "rz",
                    "sweep", "px", "py", "pz", "sx", "sy", "sz", "opensim_length", "points",
                    "t1x", "t1y", "t1z", "t2x", "t2y", "t2z"])
        for surface, dims, quadrant, pose_name, pose, sweep, p, s in rows:
            length, n, t1, t2 = opensim_sample(surface, dims, quadrant, pose, p, s)
            cyl_len = dims[1] if surface == "cylinder" else math.nan
            w.writerow([surface, repr(dims[0]), repr(cyl_len), quadrant, pose_name]
                       + [repr(x) for x in pose[0]] + [repr(x) for x in pose[1]] + [sweep]
                       + [repr(x) for x in p] + [repr(x) for x in s] + [repr(length), n]
                       + [repr(x) for x in t1] + [repr(x) for x in t2])


if __name__ == "__main__":
    main()
    write_ellipsoids([
        ("identity", ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))),
        ("tilted", ((0.012, -0.021, 0.007), (0.3, -0.2, 0.5))),
    ])
