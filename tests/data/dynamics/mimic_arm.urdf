<?xml version="1.0"?>
<!-- Mimic joints for the coupled-coordinate tests (issue 13 §3), written for musclesim:
     `elbow` mimics `shoulder` (multiplier -0.5, offset 0.3), `slide_b` mimics `slide_a`
     (multiplier 0.7, offset -0.01) through a massless helper link; `wrist` and `elbow2` are
     independent. -->
<robot name="mimic_arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 1.5" rpy="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.3" rpy="0.3 -0.2 0.5"/>
      <mass value="1.3"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0.05 -0.6" rpy="0 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
    <mimic joint="shoulder" multiplier="-0.5" offset="0.3"/>
  </joint>
  <link name="lower">
    <inertial>
      <origin xyz="0.01 0 -0.25" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="slide_a" type="prismatic">
    <parent link="lower"/>
    <child link="helper"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/>
  </joint>
  <link name="helper"/>
  <joint name="slide_b" type="prismatic">
    <parent link="helper"/>
    <child link="slider"/>
    <origin xyz="0 0 -0.05" rpy="0 0.3 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/>
    <mimic joint="slide_a" multiplier="0.7" offset="-0.01"/>
  </joint>
  <link name="slider">
    <inertial>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="slider"/>
    <child link="hand"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin xyz="0 0.02 -0.05" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="elbow2" type="revolute">
    <parent link="upper"/>
    <child link="side"/>
    <origin xyz="0.1 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <link name="side">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>
