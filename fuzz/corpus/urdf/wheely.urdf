<?xml version="1.0"?>
<!-- Wheely, a 2.97 kg wheeled-legged quadruped, modelled from the figures in docs/physics.md
     (our own model: primitive collision shapes, inertias of the shapes). Frames: x forward, y left, z up;
     the base frame is at the centre of the base box. Every leg stacks outward: hip abduction HU (axis -x),
     hip flexion HL and knee K (lateral axes), then a driven wheel W (axis +y, so a positive wheel speed
     rolls forward on all four wheels). At q = 0 the upper leg points backward and the lower leg is folded
     forward under it; the default pose (HU -+5, HL +-30, K -+60 deg, left/right) puts each wheel 0.10 m
     below its hip, splayed outward by 5 deg. -->
<robot name="wheely">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.052"/>
      <inertia ixx="0.00284916667" ixy="0" ixz="0" iyy="0.00592626667" iyz="0" izz="0.0070221"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.15 0.1"/></geometry>
    </collision>
  </link>
  <link name="FL_hip">
    <inertial>
      <origin xyz="0 0.02775 0" rpy="0 0 0"/>
      <mass value="0.009"/>
      <inertia ixx="2.9851875e-06" ixy="0" ixz="0" iyy="1.35e-06" iyz="0" izz="2.9851875e-06"/>
    </inertial>
  </link>
  <link name="FL_upper_leg">
    <inertial>
      <origin xyz="-0.05 0.0175 0" rpy="0 0 0"/>
      <mass value="0.376"/>
      <inertia ixx="6.65833333e-05" ixy="0" ixz="0" iyy="0.000557733333" iyz="0" izz="0.000567916667"/>
    </inertial>
    <collision>
      <origin xyz="-0.05 0.0175 0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.035 0.03"/></geometry>
    </collision>
  </link>
  <link name="FL_lower_leg">
    <inertial>
      <origin xyz="0.055 0.01 0" rpy="0 0 0"/>
      <mass value="0.058"/>
      <inertia ixx="6.28333333e-06" ixy="0" ixz="0" iyy="9.90833333e-05" iyz="0" izz="9.66666667e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.055 0.01 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.02 0.03"/></geometry>
    </collision>
  </link>
  <link name="FL_wheel">
    <inertial>
      <origin xyz="0 0.0075 0" rpy="0 0 0"/>
      <mass value="0.037"/>
      <inertia ixx="2.381875e-05" ixy="0" ixz="0" iyy="4.625e-05" iyz="0" izz="2.381875e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.015"/></geometry>
    </collision>
  </link>
  <joint name="FL_HU" type="revolute">
    <parent link="base"/>
    <child link="FL_hip"/>
    <origin xyz="0.125 0.075 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="FL_HL" type="revolute">
    <parent link="FL_hip"/>
    <child link="FL_upper_leg"/>
    <origin xyz="0.0125 0.0555 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="3.14159265" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="FL_K" type="revolute">
    <parent link="FL_upper_leg"/>
    <child link="FL_lower_leg"/>
    <origin xyz="-0.1 0.0455 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159265" upper="0" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="FL_W" type="continuous">
    <parent link="FL_lower_leg"/>
    <child link="FL_wheel"/>
    <origin xyz="0.1 0.0255 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="3.43" velocity="70"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="0 -0.02775 0" rpy="0 0 0"/>
      <mass value="0.009"/>
      <inertia ixx="2.9851875e-06" ixy="0" ixz="0" iyy="1.35e-06" iyz="0" izz="2.9851875e-06"/>
    </inertial>
  </link>
  <link name="FR_upper_leg">
    <inertial>
      <origin xyz="-0.05 -0.0175 0" rpy="0 0 0"/>
      <mass value="0.376"/>
      <inertia ixx="6.65833333e-05" ixy="0" ixz="0" iyy="0.000557733333" iyz="0" izz="0.000567916667"/>
    </inertial>
    <collision>
      <origin xyz="-0.05 -0.0175 0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.035 0.03"/></geometry>
    </collision>
  </link>
  <link name="FR_lower_leg">
    <inertial>
      <origin xyz="0.055 -0.01 0" rpy="0 0 0"/>
      <mass value="0.058"/>
      <inertia ixx="6.28333333e-06" ixy="0" ixz="0" iyy="9.90833333e-05" iyz="0" izz="9.66666667e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.055 -0.01 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.02 0.03"/></geometry>
    </collision>
  </link>
  <link name="FR_wheel">
    <inertial>
      <origin xyz="0 -0.0075 0" rpy="0 0 0"/>
      <mass value="0.037"/>
      <inertia ixx="2.381875e-05" ixy="0" ixz="0" iyy="4.625e-05" iyz="0" izz="2.381875e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.015"/></geometry>
    </collision>
  </link>
  <joint name="FR_HU" type="revolute">
    <parent link="base"/>
    <child link="FR_hip"/>
    <origin xyz="0.125 -0.075 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="FR_HL" type="revolute">
    <parent link="FR_hip"/>
    <child link="FR_upper_leg"/>
    <origin xyz="0.0125 -0.0555 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="0" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="FR_K" type="revolute">
    <parent link="FR_upper_leg"/>
    <child link="FR_lower_leg"/>
    <origin xyz="-0.1 -0.0455 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.14159265" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="FR_W" type="continuous">
    <parent link="FR_lower_leg"/>
    <child link="FR_wheel"/>
    <origin xyz="0.1 -0.0255 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="3.43" velocity="70"/>
  </joint>
  <link name="BL_hip">
    <inertial>
      <origin xyz="0 0.02775 0" rpy="0 0 0"/>
      <mass value="0.009"/>
      <inertia ixx="2.9851875e-06" ixy="0" ixz="0" iyy="1.35e-06" iyz="0" izz="2.9851875e-06"/>
    </inertial>
  </link>
  <link name="BL_upper_leg">
    <inertial>
      <origin xyz="-0.05 0.0175 0" rpy="0 0 0"/>
      <mass value="0.376"/>
      <inertia ixx="6.65833333e-05" ixy="0" ixz="0" iyy="0.000557733333" iyz="0" izz="0.000567916667"/>
    </inertial>
    <collision>
      <origin xyz="-0.05 0.0175 0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.035 0.03"/></geometry>
    </collision>
  </link>
  <link name="BL_lower_leg">
    <inertial>
      <origin xyz="0.055 0.01 0" rpy="0 0 0"/>
      <mass value="0.058"/>
      <inertia ixx="6.28333333e-06" ixy="0" ixz="0" iyy="9.90833333e-05" iyz="0" izz="9.66666667e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.055 0.01 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.02 0.03"/></geometry>
    </collision>
  </link>
  <link name="BL_wheel">
    <inertial>
      <origin xyz="0 0.0075 0" rpy="0 0 0"/>
      <mass value="0.037"/>
      <inertia ixx="2.381875e-05" ixy="0" ixz="0" iyy="4.625e-05" iyz="0" izz="2.381875e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.015"/></geometry>
    </collision>
  </link>
  <joint name="BL_HU" type="revolute">
    <parent link="base"/>
    <child link="BL_hip"/>
    <origin xyz="-0.125 0.075 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="BL_HL" type="revolute">
    <parent link="BL_hip"/>
    <child link="BL_upper_leg"/>
    <origin xyz="-0.0125 0.0555 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="3.14159265" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="BL_K" type="revolute">
    <parent link="BL_upper_leg"/>
    <child link="BL_lower_leg"/>
    <origin xyz="-0.1 0.0455 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159265" upper="0" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="BL_W" type="continuous">
    <parent link="BL_lower_leg"/>
    <child link="BL_wheel"/>
    <origin xyz="0.1 0.0255 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="3.43" velocity="70"/>
  </joint>
  <link name="BR_hip">
    <inertial>
      <origin xyz="0 -0.02775 0" rpy="0 0 0"/>
      <mass value="0.009"/>
      <inertia ixx="2.9851875e-06" ixy="0" ixz="0" iyy="1.35e-06" iyz="0" izz="2.9851875e-06"/>
    </inertial>
  </link>
  <link name="BR_upper_leg">
    <inertial>
      <origin xyz="-0.05 -0.0175 0" rpy="0 0 0"/>
      <mass value="0.376"/>
      <inertia ixx="6.65833333e-05" ixy="0" ixz="0" iyy="0.000557733333" iyz="0" izz="0.000567916667"/>
    </inertial>
    <collision>
      <origin xyz="-0.05 -0.0175 0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.035 0.03"/></geometry>
    </collision>
  </link>
  <link name="BR_lower_leg">
    <inertial>
      <origin xyz="0.055 -0.01 0" rpy="0 0 0"/>
      <mass value="0.058"/>
      <inertia ixx="6.28333333e-06" ixy="0" ixz="0" iyy="9.90833333e-05" iyz="0" izz="9.66666667e-05"/>
    </inertial>
    <collision>
      <origin xyz="0.055 -0.01 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.02 0.03"/></geometry>
    </collision>
  </link>
  <link name="BR_wheel">
    <inertial>
      <origin xyz="0 -0.0075 0" rpy="0 0 0"/>
      <mass value="0.037"/>
      <inertia ixx="2.381875e-05" ixy="0" ixz="0" iyy="4.625e-05" iyz="0" izz="2.381875e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.015"/></geometry>
    </collision>
  </link>
  <joint name="BR_HU" type="revolute">
    <parent link="base"/>
    <child link="BR_hip"/>
    <origin xyz="-0.125 -0.075 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="BR_HL" type="revolute">
    <parent link="BR_hip"/>
    <child link="BR_upper_leg"/>
    <origin xyz="-0.0125 -0.0555 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="0" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="BR_K" type="revolute">
    <parent link="BR_upper_leg"/>
    <child link="BR_lower_leg"/>
    <origin xyz="-0.1 -0.0455 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.14159265" effort="6.86" velocity="8.06"/>
  </joint>
  <joint name="BR_W" type="continuous">
    <parent link="BR_lower_leg"/>
    <child link="BR_wheel"/>
    <origin xyz="0.1 -0.0255 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="3.43" velocity="70"/>
  </joint>
</robot>
