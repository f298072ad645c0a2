<?xml version="1.0"?>
<package format="3">
  <name>quadwheel_description</name>
  <version>0.1.0</version>
  <description>A wheeled quadruped written for the Wheely loader's tests, in the layout of a ROS description package.</description>
  <maintainer email="tests@example.org">tests</maintainer>
  <license>MIT</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <exec_depend>xacro</exec_depend>
</package>
