# Integration tests for usvt-record / usvt-play (domains 34-36; MCAP interop 33 and 43).
add_executable(usvt_test_record_publisher record_publisher.cpp)
target_link_libraries(usvt_test_record_publisher PRIVATE usvt::dds usvt_test_support usvt::warnings)

usvt_add_test(usvt_integration_record_tests
  SOURCES record_test.cpp
  LIBS usvt::mcap usvt::dds usvt_test_support
  LABELS integration
  DOMAINS 34 35 36)
add_dependencies(usvt_integration_record_tests usvt-record usvt-play usvt_test_record_publisher)

# Interop with npm's @mcap/core and @foxglove/omgidl-serialization; skipped (77) without node/npm.
add_test(NAME usvt_integration_record_interop
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/interop_test.sh" $<TARGET_FILE:usvt-record>
                 $<TARGET_FILE:usvt_test_record_publisher> "${CMAKE_CURRENT_SOURCE_DIR}/js"
                 "${CMAKE_CURRENT_BINARY_DIR}/interop" "${USVT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml" 33)
set_tests_properties(usvt_integration_record_interop PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
usvt_test_domains(usvt_integration_record_interop 33)

# The same interop on a recording of the five stage processes in lockstep: every topic the pipeline publishes,
# every message decoded by Foxglove's decoder (domain 43); skipped (77) without node/npm.
add_test(NAME usvt_integration_record_interop_pipeline
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/interop_pipeline.sh" ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                 "${CMAKE_CURRENT_SOURCE_DIR}/js" "${CMAKE_CURRENT_BINARY_DIR}/interop" 43)
set_tests_properties(usvt_integration_record_interop_pipeline PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                     TIMEOUT 300)
usvt_test_domains(usvt_integration_record_interop_pipeline 43)
