# services/ingest: usvt::ingest (lib/, no DDS: dataset replay, pacing, live sensors, datagram and NMEA formats)
# and the usvt-sensor-send tool. The DDS process (src/main.cpp, target usvt-ingest) links usvt::ingest.

add_library(usvt_ingest STATIC
  lib/src/config.cpp
  lib/src/datagram.cpp
  lib/src/flow_window.cpp
  lib/src/io.cpp
  lib/src/live_camera.cpp
  lib/src/live_sources.cpp
  lib/src/nmea.cpp
  lib/src/replay_clock.cpp
  lib/src/replay_source.cpp
  lib/src/ros2_config.cpp
  lib/src/ros2_decode.cpp
  lib/src/sensor_clock.cpp
  lib/src/sensor_sender.cpp
)
add_library(usvt::ingest ALIAS usvt_ingest)
target_include_directories(usvt_ingest PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_ingest
  PUBLIC usvt::common usvt::dataset Threads::Threads
  PRIVATE opencv_core opencv_imgcodecs opencv_imgproc opencv_videoio usvt::warnings)
set_target_properties(usvt_ingest PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Streams a dataset sequence's radar/IMU (usvt datagrams) and GPS (NMEA) to UDP ports.
add_executable(usvt-sensor-send tools/usvt-sensor-send.cpp)
target_link_libraries(usvt-sensor-send PRIVATE usvt::ingest usvt::runtime CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-sensor-send RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# usvt-ingest: the DDS process around the library.
add_executable(usvt-ingest src/main.cpp src/flow_control.cpp src/live_node.cpp src/replay_node.cpp
                           src/ros2_sources.cpp)
target_link_libraries(usvt-ingest PRIVATE usvt::ingest usvt::dds usvt::ros2_dds CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-ingest RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
