# Integration tests for usvt-launch: SIGKILL one stage mid-replay, the launcher restarts it, the run completes.
set(fault_domain 12)
foreach(stage IN ITEMS ingest sync detect cluster track)
  add_test(NAME launch_kill_restart_${stage}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_replay.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${fault_domain} ${stage})
  set_tests_properties(launch_kill_restart_${stage} PROPERTIES LABELS integration TIMEOUT 150)
  math(EXPR fault_domain "${fault_domain} + 1")
endforeach()
