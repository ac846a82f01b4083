<?xml version="1.0"?>
<!-- `l` mimics `k`, which mimics `j`: a chain of couplings, refused at `l`'s mimic. -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <inertial>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="c">
    <inertial>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="d">
    <inertial>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="k" type="revolute">
    <parent link="b"/>
    <child link="c"/>
    <mimic joint="j" multiplier="2"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="l" type="revolute">
    <parent link="c"/>
    <child link="d"/>
    <mimic joint="k" multiplier="0.5"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
