usvt_add_test(usvt_runtime_tests
  SOURCES runtime_test.cpp crash_report_test.cpp
  LIBS usvt::runtime
  LABELS unit)
