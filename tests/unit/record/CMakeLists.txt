# Unit tests for services/tools/record.
usvt_add_test(usvt_unit_mcap_tests
  SOURCES mcap_test.cpp
  LIBS usvt::mcap
  LABELS unit)
usvt_add_test(usvt_unit_record_tests
  SOURCES schemas_test.cpp xcdr_test.cpp
  LIBS usvt::record
  LABELS unit)
