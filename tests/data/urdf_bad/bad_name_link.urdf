<?xml version="1.0"?>
<!-- An empty link name and a joint name with a tab (as a character reference); names with
     `/`, `.`, `$` and braces are fine (they are used by real robots). -->
<robot name="r">
  <link name="LFoot/FSR/CenterFront_sensor"/>
  <link name="">
    <inertial>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="${prefix}b.0">
    <inertial>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="j&#9;1" type="revolute">
    <parent link="LFoot/FSR/CenterFront_sensor"/>
    <child link="${prefix}b.0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
