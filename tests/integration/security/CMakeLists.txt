# DDS Security: identities from deploy/security/make-pki, real processes over loopback Cyclone DDS.
add_executable(usvt_test_secure_peer secure_peer.cpp)
target_link_libraries(usvt_test_secure_peer PRIVATE usvt::dds usvt::common usvt::warnings)

foreach(case IN ITEMS "37;authorized" "38;unauthenticated" "39;forbidden")
  list(GET case 0 domain)
  list(GET case 1 name)
  add_test(NAME security_${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh $<TARGET_FILE:usvt_test_secure_peer>
                   ${USVT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work-${name} ${domain} ${name})
  set_tests_properties(security_${name} PROPERTIES LABELS integration TIMEOUT 90 SKIP_RETURN_CODE 77)
  usvt_test_domains(security_${name} ${domain})
endforeach()

# The five real stage processes with their identities in lockstep under usvt-launch (domain 75): tracks identical
# to the same run without security (domain 76), no TrackList for an unauthenticated or foreign-CA reader, the
# detector's identity refused the tracks topic.
add_test(NAME security_pipeline_lockstep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_pipeline.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                 $<TARGET_FILE:usvt_test_secure_peer> ${CMAKE_CURRENT_BINARY_DIR}/work-pipeline 75 76)
set_tests_properties(security_pipeline_lockstep PROPERTIES LABELS integration TIMEOUT 90 SKIP_RETURN_CODE 77)
usvt_test_domains(security_pipeline_lockstep 75 76)

# usvt-spy with the tools identity against the secure pipeline (domain 58): echo, hz and health --once receive
# data, and --timeout-ms holds when nothing comes.
add_test(NAME security_spy
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_spy.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work-spy 58)
set_tests_properties(security_spy PROPERTIES LABELS integration TIMEOUT 120 SKIP_RETURN_CODE 77)
usvt_test_domains(security_spy 58)
