# Unit tests for services/tools/bus.
find_program(USVT_IDLC_EXECUTABLE idlc)
if(NOT USVT_IDLC_EXECUTABLE)
  set(USVT_IDLC_EXECUTABLE "")
endif()

# Mutable and optional members (no usvt message has them), only for these tests.
idlc_generate(TARGET usvt_bus_test_types_gen FILES bus_test_types.idl WARNINGS no-implicit-extensibility)
get_target_property(usvt_bus_test_types_sources usvt_bus_test_types_gen INTERFACE_SOURCES)
add_library(usvt_bus_test_types STATIC ${usvt_bus_test_types_sources})
add_dependencies(usvt_bus_test_types usvt_bus_test_types_gen)
set_target_properties(usvt_bus_test_types PROPERTIES LINKER_LANGUAGE C)
target_include_directories(usvt_bus_test_types PUBLIC "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(usvt_bus_test_types PUBLIC CycloneDDS::ddsc)

usvt_add_test(usvt_bus_tests
  SOURCES cdr_decoder_test.cpp idl_text_test.cpp raw_reader_test.cpp
  LIBS usvt::bus usvt::dds usvt::idl_health usvt::idl_calibration usvt::idl_detection usvt_bus_test_types
       usvt_test_support
  LABELS unit
  DOMAINS 31)
target_compile_definitions(usvt_bus_tests PRIVATE USVT_IDLC="${USVT_IDLC_EXECUTABLE}")
