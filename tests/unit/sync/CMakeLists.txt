# unit tests: sync (the usvt::sync library; no DDS)
usvt_add_test(usvt_sync_tests
  SOURCES
    test_pairing.cpp
    test_stream_ends.cpp
    test_pose.cpp
    test_projection.cpp
    test_calibration_source.cpp
    test_offline.cpp
  LIBS usvt::sync usvt::dataset
  LABELS unit)
