<?xml version="1.0"?>
<!-- Double pendulum with a fixed joint between the links and a rotated inertial frame. Written for musclesim tests. -->
<robot name="double_pendulum">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 2" rpy="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.35" rpy="0.3 -0.2 0.5"/>
      <mass value="1.3"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="bracket" type="fixed">
    <parent link="upper"/>
    <child link="elbow_block"/>
    <origin xyz="0 0 -0.7" rpy="0 0 0.4"/>
  </joint>
  <link name="elbow_block">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="elbow_block"/>
    <child link="lower"/>
    <axis xyz="0 1 1"/>
  </joint>
  <link name="lower">
    <inertial>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="lower"/>
    <child link="slider"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/>
  </joint>
  <link name="slider">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>
