# usvt-ros2-bridge: tracks and clusters as ROS 2 messages over DDS (docs/ros2.md). The conversions are a
# library of their own (usvt::ros2_convert) so tests use them without a bus.
add_library(usvt_ros2_convert STATIC src/convert.cpp)
add_library(usvt::ros2_convert ALIAS usvt_ros2_convert)
target_include_directories(usvt_ros2_convert PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(usvt_ros2_convert PUBLIC usvt::ros2_dds usvt::idl_track usvt::idl_cluster
                      PRIVATE usvt::ingest usvt::warnings)

add_executable(usvt-ros2-bridge src/main.cpp)
target_link_libraries(usvt-ros2-bridge PRIVATE usvt::ros2_convert usvt::ingest usvt::dds CLI11::CLI11
                      usvt::warnings)
install(TARGETS usvt-ros2-bridge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
