<?xml version="1.0"?>
<!-- pé: Delp 1990 -->
<robot name="foot">
  <link name="calcn"/>
  <link name="toes">
    <inertial>
      <mass value="0.20394"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="mtp_angle" type="revolute">
    <parent link="calcn"/>
    <child link="toes"/>
    <origin xyz="0.1788 -0.002 0.00108" rpy="0 0 0"/>
    <axis xyz="-0.580954 0 0.813936"/>
    <limit lower="-0.5235987756" upper="0.5235987756" effort="0" velocity="0"/>
  </joint>
</robot>
