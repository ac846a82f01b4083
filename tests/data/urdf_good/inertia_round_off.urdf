<?xml version="1.0"?>
<!-- Inertias that break the rule by round-off only, clamped silently (src/dynamics/inertia.rs):
     the icub head's zero tensor written as +-2.4e-35 kg m² (mass 1.34 kg), a negative moment
     of -5e-10 kg m² on a 1 kg link, and a triangle violation of 9e-10 kg m² (tolerance
     1.001e-9 kg m²). -->
<robot name="round_off">
  <link name="base"/>
  <link name="head">
    <inertial>
      <mass value="1.34"/>
      <inertia ixx="0" ixy="2.40741e-35" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="flat">
    <inertial>
      <mass value="1"/>
      <inertia ixx="-5e-10" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="rod">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0020000009"/>
    </inertial>
  </link>
  <joint name="neck" type="revolute">
    <parent link="base"/>
    <child link="head"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="head"/>
    <child link="flat"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="flat"/>
    <child link="rod"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
