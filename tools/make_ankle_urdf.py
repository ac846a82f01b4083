#!/usr/bin/env python3
"""Writes models/thelen2003/ankle.urdf from the Delp et al. (1990) / gait2392 tables.

Source tables (carried from the project's shared reference folder into tests/data/delp1990/):
  delp1990_bodies.csv  masses, centres of mass, inertias about the centre of mass
  delp1990_joints.csv  joint offsets and axes
  delp1990_frames_knee20.csv  the tibia pose at 20 deg knee flexion (knee translation knot)
Run from the repository root: python3 tools/make_ankle_urdf.py
"""
import csv, os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "tests", "data", "delp1990")


def rows(name):
    with open(os.path.join(DATA, name)) as f:
        return list(csv.DictReader(l for l in f if not l.startswith("#")))


bodies = {r["body"]: r for r in rows("delp1990_bodies.csv")}
joints = {}
for r in rows("delp1990_joints.csv"):
    joints.setdefault(r["joint"], []).append(r)
frames = {(r["expressed_in"], r["body"]): r for r in rows("delp1990_frames_knee20.csv")}


def g(x):
    return repr(float(x))


def inertial(b):
    r = bodies[b]
    return (
        f'    <inertial>\n'
        f'      <origin xyz="{g(r["com_x_m"])} {g(r["com_y_m"])} {g(r["com_z_m"])}" rpy="0 0 0"/>\n'
        f'      <mass value="{g(r["mass_kg"])}"/>\n'
        f'      <inertia ixx="{g(r["ixx_kg_m2"])}" ixy="{g(r["ixy_kg_m2"])}" ixz="{g(r["ixz_kg_m2"])}" '
        f'iyy="{g(r["iyy_kg_m2"])}" iyz="{g(r["iyz_kg_m2"])}" izz="{g(r["izz_kg_m2"])}"/>\n'
        f'    </inertial>\n'
    )


def rot1(j):
    r = next(x for x in joints[j] if x["transform_axis"] == "rotation1")
    return r


knee_t = frames[("femur_r", "tibia_r")]
ankle = rot1("ankle_r")
sub = rot1("subtalar_r")
mtp = rot1("mtp_r")
knee = rot1("knee_r")

out = []
out.append('<?xml version="1.0"?>\n')
out.append("""<!--
  Lower leg of Delp et al. (1990), IEEE Trans Biomed Eng 37:757-767, as distributed in OpenSim's
  gait2392_thelen2003muscle.osim (opensim-models; file sha256
  3af1ca20aa87bc88b0b8cd54f2504331afa2aa03537cc868f1175fa1f50f3c0f), right leg, for the ankle
  simulations of Thelen (2003). Written by tools/make_ankle_urdf.py from tests/data/delp1990/*.csv.

  Frames: x anterior, y superior, z lateral (right leg); all link frames parallel at q = 0.
  femur_r is the root (fixed to the world). Units: m, kg, kg m^2, rad.

  knee_r: a revolute joint about z placed at the tibia pose of 20 deg flexion. Delp's knee
    translates the tibia with the knee angle (two cubic splines); here the translation is frozen
    at its 20-degree knot (tibia origin (-0.0010000018, -0.3976, 0) in femur_r): exact at
    knee_r = -0.3490659 rad (20 deg flexion, the paper's posture), an approximation elsewhere.
    Negative = flexion.
  ankle_r: revolute about Delp's oblique ankle axis; positive = dorsiflexion.
  subtalar_r, mtp_r: fixed at 0 (the paper's 3-segment leg).
  The geometry is used unscaled as the 1.75 m young male of the paper (gait2392's slack lengths
  and Thelen's Table 2 fit these paths unscaled; see the README).
-->
""")
out.append('<robot name="thelen2003_ankle">\n')
for b in ["femur_r", "tibia_r", "talus_r", "calcn_r", "toes_r"]:
    out.append(f'  <link name="{b}">\n' + inertial(b) + "  </link>\n")

out.append(f"""  <joint name="knee_r" type="revolute">
    <parent link="femur_r"/>
    <child link="tibia_r"/>
    <origin xyz="{g(knee_t['origin_x_m'])} {g(knee_t['origin_y_m'])} {g(knee_t['origin_z_m'])}" rpy="0 0 0"/>
    <axis xyz="{g(knee['axis_x'])} {g(knee['axis_y'])} {g(knee['axis_z'])}"/>
    <limit lower="{g(knee['coordinate_range_min_rad'])}" upper="{g(knee['coordinate_range_max_rad'])}" effort="0" velocity="0"/>
  </joint>
  <joint name="ankle_r" type="revolute">
    <parent link="tibia_r"/>
    <child link="talus_r"/>
    <origin xyz="{g(ankle['parent_offset_tx_m'])} {g(ankle['parent_offset_ty_m'])} {g(ankle['parent_offset_tz_m'])}" rpy="0 0 0"/>
    <axis xyz="{g(ankle['axis_x'])} {g(ankle['axis_y'])} {g(ankle['axis_z'])}"/>
    <limit lower="{g(ankle['coordinate_range_min_rad'])}" upper="{g(ankle['coordinate_range_max_rad'])}" effort="0" velocity="0"/>
  </joint>
  <!-- subtalar_r: Delp axis ({sub['axis_x']} {sub['axis_y']} {sub['axis_z']}), held at 0 -->
  <joint name="subtalar_r" type="fixed">
    <parent link="talus_r"/>
    <child link="calcn_r"/>
    <origin xyz="{g(sub['parent_offset_tx_m'])} {g(sub['parent_offset_ty_m'])} {g(sub['parent_offset_tz_m'])}" rpy="0 0 0"/>
  </joint>
  <!-- mtp_r: Delp axis ({mtp['axis_x']} {mtp['axis_y']} {mtp['axis_z']}), held at 0 -->
  <joint name="mtp_r" type="fixed">
    <parent link="calcn_r"/>
    <child link="toes_r"/>
    <origin xyz="{g(mtp['parent_offset_tx_m'])} {g(mtp['parent_offset_ty_m'])} {g(mtp['parent_offset_tz_m'])}" rpy="0 0 0"/>
  </joint>
</robot>
""")
with open(os.path.join(ROOT, "models", "thelen2003", "ankle.urdf"), "w") as f:
    f.write("".join(out))
print("wrote models/thelen2003/ankle.urdf")
