# Unit tests for services/tools/record.
usvt_add_test(usvt_unit_mcap_tests
  SOURCES mcap_test.cpp
  LIBS usvt::mcap
  LABELS unit)
