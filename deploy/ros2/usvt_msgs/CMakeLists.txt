# usvt_msgs for a ROS 2 workspace (colcon build): the messages usvt-ros2-bridge publishes. Not part of the
# usvt build; usvt itself needs no ROS 2 (its IDL twin is idl/ros2/usvt_msgs.idl).
cmake_minimum_required(VERSION 3.16)
project(usvt_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Track.msg"
  "msg/TrackArray.msg"
  "msg/Cluster.msg"
  "msg/ClusterArray.msg"
  DEPENDENCIES std_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
