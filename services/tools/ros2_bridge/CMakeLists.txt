# usvt-ros2-bridge: tracks and clusters as ROS 2 messages over DDS (docs/ros2.md). The conversions are a
# library of their own (usvt::ros2_convert) so tests use them without a bus.
# The .msg texts of deploy/ros2, embedded for the MCAP ros2msg schemas (src/ros2msg_schema.hpp).
set(usvt_ros2_definitions "")
set(usvt_ros2_msgs
    msg_definitions/builtin_interfaces/Time.msg
    msg_definitions/geometry_msgs/Point.msg
    msg_definitions/geometry_msgs/Pose.msg
    msg_definitions/geometry_msgs/PoseWithCovariance.msg
    msg_definitions/geometry_msgs/Quaternion.msg
    msg_definitions/geometry_msgs/Vector3.msg
    msg_definitions/sensor_msgs/CompressedImage.msg
    msg_definitions/sensor_msgs/Image.msg
    msg_definitions/sensor_msgs/Imu.msg
    msg_definitions/sensor_msgs/NavSatFix.msg
    msg_definitions/sensor_msgs/NavSatStatus.msg
    msg_definitions/sensor_msgs/PointCloud2.msg
    msg_definitions/sensor_msgs/PointField.msg
    msg_definitions/std_msgs/Header.msg
    msg_definitions/vision_msgs/BoundingBox2D.msg
    msg_definitions/vision_msgs/Detection2D.msg
    msg_definitions/vision_msgs/Detection2DArray.msg
    msg_definitions/vision_msgs/ObjectHypothesis.msg
    msg_definitions/vision_msgs/ObjectHypothesisWithPose.msg
    msg_definitions/vision_msgs/Point2D.msg
    msg_definitions/vision_msgs/Pose2D.msg
    usvt_msgs/msg/Cluster.msg
    usvt_msgs/msg/ClusterArray.msg
    usvt_msgs/msg/Track.msg
    usvt_msgs/msg/TrackArray.msg
)
foreach(msg IN LISTS usvt_ros2_msgs)
  # msg_definitions/<pkg>/<Name>.msg or usvt_msgs/msg/<Name>.msg -> "<pkg>/<Name>"
  get_filename_component(name "${msg}" NAME_WE)
  string(REGEX REPLACE "^msg_definitions/([^/]+)/.*" "\\1" package "${msg}")
  string(REGEX REPLACE "^([^/]+)/msg/.*" "\\1" package "${package}")
  file(READ "${USVT_SOURCE_DIR}/deploy/ros2/${msg}" text)
  string(APPEND usvt_ros2_definitions "      {\"${package}/${name}\", R\"usvtmsg(${text})usvtmsg\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${USVT_SOURCE_DIR}/deploy/ros2/${msg}")
endforeach()
set(USVT_ROS2_DEFINITIONS "${usvt_ros2_definitions}")
configure_file(definitions.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/definitions.cpp" @ONLY)

add_library(usvt_ros2_convert STATIC src/convert.cpp src/ros2msg_schema.cpp "${CMAKE_CURRENT_BINARY_DIR}/definitions.cpp")
add_library(usvt::ros2_convert ALIAS usvt_ros2_convert)
target_include_directories(usvt_ros2_convert PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(usvt_ros2_convert PUBLIC usvt::ros2_dds usvt::idl_track usvt::idl_cluster
                      PRIVATE usvt::ingest usvt::warnings)

add_executable(usvt-ros2-bridge src/main.cpp)
target_link_libraries(usvt-ros2-bridge PRIVATE usvt::ros2_convert usvt::ingest usvt::dds usvt::mcap CLI11::CLI11
                      usvt::warnings)
install(TARGETS usvt-ros2-bridge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
