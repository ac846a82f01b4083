<?xml version="1.0"?>
<!-- A triangle violation of 1e-8 kg m² on a 1 kg link: ten times the round-off tolerance
     (1e-9 x max(I_max, m x 1 m²) + 1e-12 = 1.001e-9 kg m²), so refused with the hint naming
     the balance-inertia flag (tests/it/urdf_corpus.rs, tests/it/bad_inputs.rs). -->
<robot name="r">
  <link name="a"/>
  <link name="b">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001"
               iyz="0" izz="0.00200001"/>
    </inertial>
  </link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
