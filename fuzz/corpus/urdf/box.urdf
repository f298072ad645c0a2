<?xml version="1.0"?>
<!-- A free 1 kg box, 0.2 x 0.2 x 0.1 m, inertia of the solid box: for free-fall and friction tests. -->
<robot name="box">
  <link name="box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00416666667" ixy="0" ixz="0" iyy="0.00416666667" iyz="0" izz="0.00666666667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.1"/></geometry>
    </collision>
  </link>
</robot>
