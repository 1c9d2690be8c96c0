<?xml version="1.0"?>
<package format="3">
  <name>usvt_msgs</name>
  <version>0.1.0</version>
  <description>Messages of usvt's tracks and radar clusters, as usvt-ros2-bridge publishes them.</description>
  <maintainer email="usvt@localhost">usvt</maintainer>
  <license>TBD</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
