<?xml version="1.0"?>
<!-- gait2392's right leg (tests/data/opensim_models/gait2392_thelen2003muscle.osim, CC BY 3.0,
     credits in tests/data/opensim_models/README.md) with the pelvis welded at its default pose:
     a translation by tools/gait2392_leg.py until `musclesim import` exists. Massless links
     `<joint>_after_<axis>` carry the CustomJoints' successive axes (translations, then rotations). -->
<robot name="gait2392_leg">
  <link name="ground"/>
  <link name="pelvis">
    <inertial>
      <origin xyz="-0.0707 0.0 0.0" rpy="0 0 0"/>
      <mass value="11.777"/>
      <inertia ixx="0.1028" ixy="0.0" ixz="0.0" iyy="0.0871" iyz="0.0" izz="0.0579"/>
    </inertial>
  </link>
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
  <link name="hip_r_after_rotation1"/>
  <link name="hip_r_after_rotation2"/>
  <link name="knee_r_after_translation1"/>
  <link name="knee_r_after_translation2"/>
  <joint name="ground_pelvis" type="fixed">
    <parent link="ground"/>
    <child link="pelvis"/>
    <origin xyz="0.0 0.95 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="hip_flexion_r" type="revolute">
    <parent link="pelvis"/>
    <child link="hip_r_after_rotation1"/>
    <origin xyz="-0.0707 -0.0661 0.0835" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.0943951" upper="2.0943951" effort="0" velocity="0"/>
  </joint>
  <joint name="hip_adduction_r" type="revolute">
    <parent link="hip_r_after_rotation1"/>
    <child link="hip_r_after_rotation2"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-2.0943951" upper="2.0943951" effort="0" velocity="0"/>
  </joint>
  <joint name="hip_rotation_r" type="revolute">
    <parent link="hip_r_after_rotation2"/>
    <child link="femur_r"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.0943951" upper="2.0943951" effort="0" velocity="0"/>
  </joint>
  <joint name="knee_r_translation1" type="prismatic">
    <parent link="femur_r"/>
    <child link="knee_r_after_translation1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-1" upper="1" effort="0" velocity="0"/>
  </joint>
  <joint name="knee_r_translation2" type="prismatic">
    <parent link="knee_r_after_translation1"/>
    <child link="knee_r_after_translation2"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1" upper="1" effort="0" velocity="0"/>
  </joint>
  <joint name="knee_angle_r" type="revolute">
    <parent link="knee_r_after_translation2"/>
    <child link="tibia_r"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.0943951" upper="0.17453293" effort="0" velocity="0"/>
  </joint>
  <joint name="ankle_angle_r" type="revolute">
    <parent link="tibia_r"/>
    <child link="talus_r"/>
    <origin xyz="0.0 -0.43 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="-0.10501354951145875 -0.17402244919041737 0.9791263154449344"/>
    <limit lower="-1.57079633" upper="1.57079633" effort="0" velocity="0"/>
  </joint>
  <joint name="subtalar_angle_r" type="revolute">
    <parent link="talus_r"/>
    <child link="calcn_r"/>
    <origin xyz="-0.04877 -0.04195 0.00792" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.7871796068877029 0.6047474576089907 -0.12094948952179817"/>
    <limit lower="-1.57079633" upper="1.57079633" effort="0" velocity="0"/>
  </joint>
  <joint name="mtp_angle_r" type="revolute">
    <parent link="calcn_r"/>
    <child link="toes_r"/>
    <origin xyz="0.1788 -0.002 0.00108" rpy="0.0 -0.0 0.0"/>
    <axis xyz="-0.5809543982451424 0.0 0.8139361075413872"/>
    <limit lower="-1.57079633" upper="1.57079633" effort="0" velocity="0"/>
  </joint>
</robot>
