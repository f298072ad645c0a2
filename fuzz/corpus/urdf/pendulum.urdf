<?xml version="1.0"?>
<!-- A passive pendulum: a 1 kg ball (radius 0.05 m) on a 0.5 m massless arm, hinged to the world about y. -->
<robot name="pendulum">
  <link name="world"/>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="pivot" type="continuous">
    <parent link="world"/>
    <child link="bob"/>
    <origin xyz="0 0 2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
