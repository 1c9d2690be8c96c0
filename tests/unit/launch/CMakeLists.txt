usvt_add_test(usvt_unit_launch_tests
  SOURCES launch_test.cpp
  LIBS usvt::launch
  LABELS unit)
