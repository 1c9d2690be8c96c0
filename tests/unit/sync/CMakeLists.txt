# unit tests: sync (the usvt::sync library; no DDS)
usvt_add_test(usvt_sync_tests
  SOURCES
    test_pairing.cpp
    test_pose.cpp
    test_projection.cpp
    test_calibration_source.cpp
  LIBS usvt::sync usvt::dataset
  LABELS unit)
