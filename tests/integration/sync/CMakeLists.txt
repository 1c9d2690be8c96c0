# Integration test for usvt-sync's latched calibration (domain 41): a reader process that starts after the
# calibration was published receives it from the writer's transient-local history.
add_executable(usvt_test_calibration_late_reader calibration_late_reader.cpp)
target_link_libraries(usvt_test_calibration_late_reader PRIVATE usvt::dds usvt::dataset usvt::warnings)

usvt_add_test(usvt_integration_sync_tests
  SOURCES late_joiner_test.cpp
  LIBS usvt::dds usvt::dataset usvt_test_support
  LABELS integration
  DOMAINS 41)
add_dependencies(usvt_integration_sync_tests usvt_test_calibration_late_reader usvt-sync)
