usvt_add_test(usvt_ingest_tests
  SOURCES
    test_datagram.cpp
    test_jpeg_config.cpp
    test_live.cpp
    test_nmea.cpp
    test_replay_clock.cpp
    test_replay_source.cpp
  LIBS usvt::ingest usvt::dataset opencv_core opencv_imgcodecs opencv_videoio util
  LABELS unit)
target_compile_definitions(usvt_ingest_tests PRIVATE USVT_SENSOR_SEND="$<TARGET_FILE:usvt-sensor-send>")
add_dependencies(usvt_ingest_tests usvt-sensor-send)
