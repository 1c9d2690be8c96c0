# Lockstep flow control of the five-process pipeline (issue #10): ingest keeps a bounded window of frames in
# flight beyond the tracker's last output. Domains 80-82.
usvt_add_test(usvt_flow_window_tests
  SOURCES flow_window_test.cpp
  LIBS usvt::ingest
  LABELS unit)

foreach(case IN ITEMS "80;3;1" "81;8;1" "82;4;3")
  list(GET case 0 domain)
  list(GET case 1 window)
  list(GET case 2 passes)
  if(passes EQUAL 1)
    set(name flow_lockstep_window_${window})
  else()
    set(name flow_lockstep_loop_${passes}_passes)
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flow_window.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${window} ${passes})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT 120)
  usvt_test_domains(${name} ${domain})
endforeach()

# SIGKILL to the tracker mid-replay in lockstep: ingest is not deadlocked, the replay completes. Domain 73.
add_test(NAME flow_lockstep_tracker_restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_restart.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR} 73)
set_tests_properties(flow_lockstep_tracker_restart PROPERTIES LABELS integration TIMEOUT 150)
usvt_test_domains(flow_lockstep_tracker_restart 73)
