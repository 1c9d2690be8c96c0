# unit tests: track
usvt_add_test(usvt_track_tests
  SOURCES test_parity.cpp test_bytetrack.cpp test_sort.cpp test_rcm.cpp test_tracker_misc.cpp test_iou.cpp test_time_base.cpp test_bounds.cpp test_fusion.cpp test_world_state.cpp
  LIBS usvt::track
  LABELS unit)
usvt_add_test(usvt_track_offline_tests
  SOURCES test_det_class.cpp
  LIBS usvt::pipeline usvt::sim
  LABELS unit)
usvt_add_test(usvt_track_cmc_tests
  SOURCES test_cmc.cpp
  LIBS usvt::track
  LABELS unit)
usvt_add_test(usvt_track_cmc_sim_tests
  SOURCES test_cmc_sim.cpp
  LIBS usvt::track usvt::sim usvt::sync usvt::detect
  LABELS unit)
usvt_add_test(usvt_track_frame_join_tests
  SOURCES test_frame_join.cpp
  LIBS usvt::track
  LABELS unit)
