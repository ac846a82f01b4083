<?xml version="1.0"?>
<!-- A generic two-joint arm for the commands-on-any-model tests (tests/it/generic.rs, issue 15):
     y up (gravity in the muscle file), shoulder and elbow about z. Written for musclesim; the
     numbers are plausible, not any person's. -->
<robot name="generic_arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="3.0" effort="1000" velocity="20"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0 -0.15 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.015" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.015"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 -0.3 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.4" effort="1000" velocity="20"/>
  </joint>
  <link name="lower">
    <inertial>
      <origin xyz="0 -0.12 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.008"/>
    </inertial>
  </link>
</robot>
