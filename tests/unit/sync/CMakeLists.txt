# unit tests: sync (the usvt::sync library; no DDS)
usvt_add_test(usvt_sync_tests
  SOURCES
    pairing_test.cpp
    stream_ends_test.cpp
    pose_test.cpp
    projection_test.cpp
    calibration_source_test.cpp
    offline_test.cpp
  LIBS usvt::sync usvt::dataset
  LABELS unit)
