# usvt::foxglove without DDS (JSON writer, conversion of decoded samples).
usvt_add_test(usvt_unit_foxglove_tests
  SOURCES convert_test.cpp
  LIBS usvt::foxglove
  LABELS unit)

# usvt-foxglove against the Foxglove WebSocket protocol client from npm (domain 44); skipped (77) without
# node/npm or without the server (no Boost).
if(TARGET usvt-foxglove)
  add_test(NAME usvt_integration_foxglove_live
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/live_test.sh" $<TARGET_FILE:usvt-foxglove>
                   $<TARGET_FILE:usvt_test_record_publisher> "${CMAKE_CURRENT_SOURCE_DIR}/js"
                   "${CMAKE_CURRENT_BINARY_DIR}/live" "${USVT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml" 44)
  set_tests_properties(usvt_integration_foxglove_live PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       TIMEOUT 180)
  usvt_test_domains(usvt_integration_foxglove_live 44)
endif()
