# Integration tests for usvt-spy.
# A publisher of a test-only type (spy_probe.idl); only this publisher is built with it, never the spy.
idlc_generate(TARGET usvt_test_spy_probe_gen FILES spy_probe.idl WARNINGS no-implicit-extensibility)
get_target_property(usvt_test_spy_probe_sources usvt_test_spy_probe_gen INTERFACE_SOURCES)
add_library(usvt_test_spy_probe STATIC ${usvt_test_spy_probe_sources})
add_dependencies(usvt_test_spy_probe usvt_test_spy_probe_gen)
set_target_properties(usvt_test_spy_probe PROPERTIES LINKER_LANGUAGE C)
target_include_directories(usvt_test_spy_probe PUBLIC "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(usvt_test_spy_probe PUBLIC CycloneDDS::ddsc)

add_executable(usvt_test_spy_publisher spy_publisher.cpp)
target_link_libraries(usvt_test_spy_publisher PRIVATE usvt_test_spy_probe usvt::dds usvt::warnings)

find_program(USVT_SPY_IDLC idlc)
if(NOT USVT_SPY_IDLC)
  set(USVT_SPY_IDLC "")
endif()
usvt_add_test(usvt_integration_spy_tests
  SOURCES spy_test.cpp
  LIBS usvt_test_support
  LABELS integration
  DOMAINS 32)
target_compile_definitions(usvt_integration_spy_tests PRIVATE USVT_IDLC="${USVT_SPY_IDLC}")
add_dependencies(usvt_integration_spy_tests usvt_test_spy_publisher usvt-spy usvt-sim usvt-sync usvt-ingest)
