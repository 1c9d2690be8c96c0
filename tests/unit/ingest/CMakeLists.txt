usvt_add_test(usvt_ingest_tests
  SOURCES
    datagram_test.cpp
    jpeg_config_test.cpp
    live_test.cpp
    nmea_test.cpp
    replay_clock_test.cpp
    replay_source_test.cpp
    ros2_config_test.cpp
    ros2_decode_test.cpp
  LIBS usvt::ingest usvt::dataset opencv_core opencv_imgcodecs opencv_videoio util
  LABELS unit)
target_compile_definitions(usvt_ingest_tests PRIVATE USVT_SENSOR_SEND="$<TARGET_FILE:usvt-sensor-send>")
add_dependencies(usvt_ingest_tests usvt-sensor-send)

# ROS 2 QoS profiles and type names (usvt/ros2/dds.hpp); no domain is created.
usvt_add_test(usvt_ros2_qos_tests
  SOURCES ros2_qos_test.cpp
  LIBS usvt::ros2_dds
  LABELS unit)
