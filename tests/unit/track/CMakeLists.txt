# unit tests: track
usvt_add_test(usvt_track_tests
  SOURCES parity_test.cpp bytetrack_test.cpp sort_test.cpp rcm_test.cpp tracker_misc_test.cpp iou_test.cpp time_base_test.cpp bounds_test.cpp fusion_test.cpp world_state_test.cpp
  LIBS usvt::track
  LABELS unit)
usvt_add_test(usvt_track_offline_tests
  SOURCES det_class_test.cpp
  LIBS usvt::pipeline usvt::sim
  LABELS unit)
usvt_add_test(usvt_track_cmc_tests
  SOURCES cmc_test.cpp
  LIBS usvt::track
  LABELS unit)
usvt_add_test(usvt_track_cmc_sim_tests
  SOURCES cmc_sim_test.cpp
  LIBS usvt::track usvt::sim usvt::sync usvt::detect
  LABELS unit)
usvt_add_test(usvt_track_frame_join_tests
  SOURCES frame_join_test.cpp
  LIBS usvt::track
  LABELS unit)
