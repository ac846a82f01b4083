<?xml version="1.0"?>
<!--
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
<robot name="thelen2003_ankle">
  <link name="femur_r">
    <inertial>
      <origin xyz="0.0 -0.17 0.0" rpy="0 0 0"/>
      <mass value="9.3014"/>
      <inertia ixx="0.1339" ixy="0.0" ixz="0.0" iyy="0.0351" iyz="0.0" izz="0.1412"/>
    </inertial>
  </link>
  <link name="tibia_r">
    <inertial>
      <origin xyz="0.0 -0.1867 0.0" rpy="0 0 0"/>
      <mass value="3.7075"/>
      <inertia ixx="0.0504" ixy="0.0" ixz="0.0" iyy="0.0051" iyz="0.0" izz="0.0511"/>
    </inertial>
  </link>
  <link name="talus_r">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
  </link>
  <link name="calcn_r">
    <inertial>
      <origin xyz="0.1 0.03 0.0" rpy="0 0 0"/>
      <mass value="1.25"/>
      <inertia ixx="0.0014" ixy="0.0" ixz="0.0" iyy="0.0039" iyz="0.0" izz="0.0041"/>
    </inertial>
  </link>
  <link name="toes_r">
    <inertial>
      <origin xyz="0.0346 0.006 -0.0175" rpy="0 0 0"/>
      <mass value="0.2166"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0002" iyz="0.0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="knee_r" type="revolute">
    <parent link="femur_r"/>
    <child link="tibia_r"/>
    <origin xyz="-0.0010000017556900664 -0.39759999898997833 0.0" rpy="0 0 0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.0943951" upper="0.17453293" effort="0" velocity="0"/>
  </joint>
  <joint name="ankle_r" type="revolute">
    <parent link="tibia_r"/>
    <child link="talus_r"/>
    <origin xyz="0.0 -0.43 0.0" rpy="0 0 0"/>
    <axis xyz="-0.10501355 -0.17402245 0.97912632"/>
    <limit lower="-1.57079633" upper="1.57079633" effort="0" velocity="0"/>
  </joint>
  <!-- subtalar_r: Delp axis (0.78717961 0.60474746 -0.12094949), held at 0 -->
  <joint name="subtalar_r" type="fixed">
    <parent link="talus_r"/>
    <child link="calcn_r"/>
    <origin xyz="-0.04877 -0.04195 0.00792" rpy="0 0 0"/>
  </joint>
  <!-- mtp_r: Delp axis (-0.5809544 0.0 0.81393611), held at 0 -->
  <joint name="mtp_r" type="fixed">
    <parent link="calcn_r"/>
    <child link="toes_r"/>
    <origin xyz="0.1788 -0.002 0.00108" rpy="0 0 0"/>
  </joint>
</robot>
