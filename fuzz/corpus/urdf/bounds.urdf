<robot name="bounds">
  <link name="heavy">
    <inertial><origin xyz="100 -100 0"/><mass value="1e4"/><inertia ixx="1e8" ixy="0" ixz="0" iyy="1e8" iyz="0" izz="1e8"/></inertial>
    <collision><origin xyz="0 0 100"/><geometry><box size="100 100 100"/></geometry></collision>
  </link>
  <link name="light">
    <inertial><mass value="1e-6"/><inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/></inertial>
    <collision><geometry><sphere radius="100"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <origin xyz="-100 0 100"/><parent link="heavy"/><child link="light"/><axis xyz="1 0 0"/>
    <limit lower="-100" upper="100" effort="1e308" velocity="1e308"/>
  </joint>
</robot>
