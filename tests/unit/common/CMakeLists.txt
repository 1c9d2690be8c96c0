usvt_add_test(usvt_common_tests
  SOURCES config_test.cpp
  LIBS usvt::common
  LABELS unit)
