<?xml version="1.0" encoding="utf-8"?>
<!-- =================================================================================== -->
<!-- |    This document was written for the Wheely loader's tests in the style of an     | -->
<!-- |    expanded xacro robot description (quadwheel.urdf.xacro); it is no real robot.  | -->
<!-- =================================================================================== -->
<!-- A 13.3 kg wheeled quadruped: a massless base_footprint root, fixed IMU, lidar and camera links (the IMU with
     Unitree-style zero mass, the camera with no inertial at all), massless foot frames, package:// meshes (the
     collision mesh ships in meshes/collision/, the visual .dae files do not, as visuals are never read). -->
<robot name="quadwheel">
  <material name="black">
    <color rgba="0.1 0.1 0.1 1.0"/>
  </material>
  <material name="orange">
    <color rgba="1.0 0.42 0.04 1.0"/>
  </material>
  <link name="base_footprint"/>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin rpy="0 0 0" xyz="0 0 0.48"/>
  </joint>
  <link name="base_link">
    <visual>
      ,origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/base.dae" scale="1 1 1"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/collision/base_collision.stl" scale="1 1 1"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.01 0 0.005"/>
      <mass value="6.0"/>
      <inertia ixx="0.025" ixy="0" ixz="0.001" iyy="0.085" iyz="0" izz="0.095"/>
    </inertial>
  </link>
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/>
    <child link="imu_link"/>
    <origin rpy="0 0 0" xyz="-0.02 0 0.03"/>
  </joint>
  <link name="imu_link">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidaR_link"/>
    <origin rpy="0 0 1.5707963267948966" xyz="0.15 0 0.08"/>
  </joint>
  <link name="lidar_link">
    <visual>
     o <rigin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/lidar.dae"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <geometry>
        <cylinder length="0.05" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.00015"/>
    </inertial>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera_link"/>
    <origin rpy="0 0.5 0" xyz="0.215 0 0.02"/>
  </joint>
  <link name="camera_link">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.03 0.1 0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="camera_optical_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_optical_frame"/>
    <origin rpy="-1.5707963267948966 0 -1.5707963267948966" xyz="0 0 0"/>
  </joint>
  <link name="camera_optical_frame"/>
  <joint name="FL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.2 0.1 0"/>
    <parent link="base_link"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-0.8" upper="0.8" velocity="30.1"/>
  </joint>
  <link name="FL_hip">
    <visual>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/hip.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0.04 0"/>
      <geometry>
        <cylinder length="0.05" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.04 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.08 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-1.5" upper="3.4" velocity="30.1"/>
  </joint>
  <link name="FL_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <geometry>
        <box size="0.03 0.03 0.2"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.8"/>
      <inertia ixx="0.0028" ixy="0" ixz="0" iyy="0.0028" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="35.5" lower="-2.7" upper="0" velocity="20.1"/>
  </joint>
  <link name="FL_calf">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.08"/>
      <geometry>
        <box size="0.02 0.02 0.16"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.15"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.00002"/>
    </inertial>
  </link>
  <joint name="FL_foot_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="FL_calf"/>
    <child link="FL_calf"/>
  </joint>
  <link name="FL_foot"/>
  <joint name="FL_wheel_joint" type="continuous">
    <origin rpy="0 0 0" xyz="0 0.03 -0.2"/>
    <parent link="FL_calf"/>
    <child link="FL_wheel"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.001" friction="0"/>
    <limit effort="10" velocity="40"/>
  </joint>
  <link name="FL_wheel">
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/wheel.dae"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.08"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00052" ixy="0" ixz="0" iyy="0.00096" dyz="0" izz="0.00052"/>
    </inertial>
  </link>
  <transmission name="FL_wheel_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="FL_wheel_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="FL_wheel_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <joint name="FR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.2 -0.1 0"/>
    <parent link="base_link"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-0.8" upper="0.8" velocity="30.1"/>
  </joint>
  <link name="FR_hip">
    <visual>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/hip.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 -0.04 0"/>
      <geometry>
        <cylinder length="0.05" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.04 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.08 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-1.5" upper="3.4" velocity="30.1"/>
  </joint>
  <link name="FR_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <geometry>
        <box size="0.03 0.03 0.2"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.8"/>
      <inertia ixx="0.0028" ixy="0" ixz="0" iyy="0.0028" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="35.5" lower="-2.7" upper="0" velocity="20.1"/>
  </joint>
  <link name="FR_calf">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.08"/>
      <geometry>
        <box size="0.02 0.02 0.16"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.15"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.00002"/>
    </inertial>
  </link>
  <joint name="FR_foot_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FR_foot"/>
  <joint name="FR_wheel_joint" type="continuous">
    <origin rpy="0 0 0" xyz="0 -0.03 -0.2"/>
    <parent link="FR_calf"/>
    <child link="FR_wheel"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.001" friction="0"/>
    <limit effort="10" velocity="40"/>
  </joint>
  <link name="FR_wheel">
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/wheel.dae"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.08"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00052" ixy="0" ixz="0" iyy="0.00096" iyz="0" izz="0.00052"/>
    </inertial>
  </link>
  <transmission name="FR_wheel_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="FR_wheel_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="FR_wheel_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <joint name="RL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.2 0.1 0"/>
    <parent link="base_link"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-0.8" upper="0.8" velocity="30.1"/>
  </joint>
  <link name="RL_hip">
    <visual>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/hip.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0.04 0"/>
      <geometry>
        <cylinder length="0.05" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.04 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.08 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-1.5" upper="3.4" velocity="30.1"/>
  </joint>
  <link name="RL_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <geometry>
        <box size="0.03 0.03 0.2"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.8"/>
      <inertia ixx="0.0028" ixy="0" ixz="0" iyy="0.0028" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="35.5" lower="-2.7" upper="0" velocity="20.1"/>
  </joint>
  <link name="RL_calf">
    <collision>
      <rigin rpy="0 0 0" xyz="0 0 -0.08"/>
      <geometry>
        <box size="0.02 0.02 0.16"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.15"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.00002"/>
    </inertial>
  </link>
  <joint name="RL_foot_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RL_foot"/>
  <joint name="RL_wheel_joint" type="continuous">
    <origin rpy="0 0 0" xyz="0 0.03 -0.2"/>
    <parent link="RL_calf"/>
    <child link="RL_wheel"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.001" friction="0"/>
    <limit effort="10" velocity="40"/>
  </joint>
  <link name="RL_wheel">
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/wheel.dae"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.08"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00052" ixy="0" ixz="0" iyy="0.00096" iyz="0" izz="0.00052"/>
    </inertial>
  </link>
  <transmission name="RL_wheel_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="RL_wheel_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="RL_wheel_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <joint name="RR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.2 -0.1 0"/>
    <parent link="base_link"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-0.8" upper="0.8" velocity="30.1"/>
  </joint>
  <link name="RR_hip">
    <visual>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/hip.dae"/>
      </geometry>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 -0.04 0"/>
      <geometry>
        <cylinder length="0.05" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.04 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.08 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="23.7" lower="-1.5" upper="3.4" velocity="30.1"/>
  </joint>
  <link name="RR_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <geometry>
        <box size="0.03 0.03 0.2"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.8"/>
      <inertia ixx="0.0028" ixy="0" ixz="0" iyy="0.0028" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0"/>
    <limit effort="35.5" lower="-2.7" upper="0" velocity="20.1"/>
  </joint>
  <link name="RR_calf">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.08"/>
      <geometry>
        <box size="0.02 0.02 0.16"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.1"/>
      <mass value="0.15"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.00002"/>
    </inertial>
  </link>
  <joint name="RR_foot_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.2"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RR_foot"/>
  <joint name="RR_wheel_joint" type="continuous">
    <origin rpy="0 0 0" xyz="0 -0.03 -0.2"/>
    <parent link="RR_calf"/>
    <child link="RR_wheel"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.001" friction="0"/>
    <limit effort="10" velocity="40"/>
  </joint>
  <link name="RR_wheel">
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://quadwheel_description/meshes/visual/wheel.dae"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.08"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00052" ixy="0" ixz="0" iyy="0.00096" iyz="0" izz="0.00052"/>
    </inertial>
  </link>
  <transmission name="RR_wheel_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="RR_wheel_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="RR_wheel_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <gazebo>
    <plugin filename="libgazebo_ros_control.so" name="gazebo_ros_control">
      <robotNamespace>/quadwheel_gazebo</robotNamespace>
    </plugin>
  </gazebo>
  <gazebo reference="imu_link">
    <gravity>true</gravity>
    <sensor name="imu_sensor" type="imu">
      <always_on>true</always_on>
      <update_rate>1000</update_rate>
    </sensor>
  </gazebo>
</robot>
