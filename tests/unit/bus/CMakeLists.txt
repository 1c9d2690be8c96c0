# Unit tests for services/tools/bus.
find_program(USVT_IDLC_EXECUTABLE idlc)
if(NOT USVT_IDLC_EXECUTABLE)
  set(USVT_IDLC_EXECUTABLE "")
endif()
usvt_add_test(usvt_bus_tests
  SOURCES cdr_decoder_test.cpp idl_text_test.cpp raw_reader_test.cpp
  LIBS usvt::bus usvt::dds usvt::idl_health usvt::idl_calibration usvt::idl_detection usvt_test_support
  LABELS unit)
target_compile_definitions(usvt_bus_tests PRIVATE USVT_IDLC="${USVT_IDLC_EXECUTABLE}")
