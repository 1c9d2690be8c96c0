# unit tests: track
usvt_add_test(usvt_track_tests
  SOURCES test_parity.cpp test_bytetrack.cpp test_sort.cpp test_rcm.cpp test_tracker_misc.cpp test_iou.cpp test_time_base.cpp test_bounds.cpp
  LIBS usvt::track
  LABELS unit)
