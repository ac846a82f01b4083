<?xml version="1.0"?>
<!-- arm26.osim (OpenSim 4.6 model, CC BY 3.0: tests/data/opensim_models/README.md) written
     into URDF by tools/arm26_to_musclesim.py, a translation until `musclesim import`
     exists. Joints are named after OpenSim's coordinates. -->
<robot name="arm26">
  <link name="ground"/>
  <link name="base"/>
  <link name="r_humerus">
    <inertial>
      <origin xyz="0.0 -0.180496 0.0" rpy="0 0 0"/>
      <mass value="1.864572"/>
      <inertia ixx="0.01481" ixy="0.0" ixz="0.0" iyy="0.004551" iyz="0.0" izz="0.013193"/>
    </inertial>
  </link>
  <link name="r_ulna_radius_hand">
    <inertial>
      <origin xyz="0.0 -0.181479 0.0" rpy="0 0 0"/>
      <mass value="1.534315"/>
      <inertia ixx="0.019281" ixy="0.0" ixz="0.0" iyy="0.001571" iyz="0.0" izz="0.020062"/>
    </inertial>
  </link>
  <joint name="offset" type="fixed">
    <parent link="ground"/>
    <child link="base"/>
    <origin xyz="0.0 0.8 0.0" rpy="0 0 0"/>
  </joint>
  <joint name="r_shoulder_elev" type="revolute">
    <parent link="base"/>
    <child link="r_humerus"/>
    <origin xyz="-0.017545 -0.007 0.17" rpy="0 0 0"/>
    <axis xyz="-0.05889802 0.0023 0.99826136"/>
    <limit lower="-1.57079633" upper="3.14159265" effort="1000" velocity="20"/>
  </joint>
  <joint name="r_elbow_flex" type="revolute">
    <parent link="r_humerus"/>
    <child link="r_ulna_radius_hand"/>
    <origin xyz="0.0061 -0.2904 -0.0123" rpy="0 0 0"/>
    <axis xyz="0.04940001 0.03660001 0.99810825"/>
    <limit lower="0.0" upper="2.26892803" effort="1000" velocity="20"/>
  </joint>
</robot>
