# unit tests: calib (the usvt::calib library of services/tools/calib; no DDS)

# Calibration estimation on synthetic scenes.
usvt_add_test(usvt_calib_tests
  SOURCES calib_estimation_test.cpp detection_tracks_test.cpp waterline_geometry_test.cpp
  LIBS usvt::calib usvt::geometry
  LABELS unit)

# usvt::calib on simulated sequences (usvt::sim, no images): the extrinsic and offset bounds of issue 5.
# Label slow instead of unit: 3-10 s here, over the timeout in a Debug sanitizer build, so CI's sanitizer phase
# (ctest -L unit) leaves them to the main phase.
usvt_add_test(usvt_calib_sim_tests
  SOURCES calib_sim_test.cpp
  LIBS usvt::calib usvt::sim
  LABELS slow)
