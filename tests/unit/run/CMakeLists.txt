# unit tests: usvt::pipeline (usvt-run's library) and the usvt-run command line on small datasets
usvt_add_test(usvt_run_tests
  SOURCES runner_test.cpp
  LIBS usvt::pipeline usvt::dataset opencv_core opencv_imgcodecs
  LABELS unit)
target_compile_definitions(usvt_run_tests PRIVATE USVT_RUN="$<TARGET_FILE:usvt-run>")
add_dependencies(usvt_run_tests usvt-run)
usvt_add_test(usvt_offline_radar_tests
  SOURCES offline_radar_test.cpp
  LIBS usvt::offline_radar usvt::pipeline usvt::sim
  LABELS unit)
