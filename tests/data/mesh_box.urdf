<?xml version="1.0"?>
<!-- One link whose collision shape is a binary STL tetrahedron scaled to 0.1 m, found relative to this file. -->
<robot name="mesh_box">
  <link name="body">
    <inertial>
      <origin xyz="0.025 0.025 0.025" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <collision>
      <geometry><mesh filename="tetra_binary.stl" scale="0.1 0.1 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><mesh filename="tetra_ascii.stl" scale="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
</robot>
