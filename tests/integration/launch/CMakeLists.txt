# Integration tests for usvt-launch: SIGKILL one stage mid-replay, the launcher restarts it, the run completes.
set(fault_domain 12)
foreach(stage IN ITEMS ingest sync detect cluster track)
  add_test(NAME launch_kill_restart_${stage}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_replay.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${fault_domain} ${stage})
  set_tests_properties(launch_kill_restart_${stage} PROPERTIES LABELS integration TIMEOUT 150)
  usvt_test_domains(launch_kill_restart_${stage} ${fault_domain})
  math(EXPR fault_domain "${fault_domain} + 1")
endforeach()

# usvt-launch's exit status (shell stages, domain 17): budget used up, restart: never, Ctrl-C / SIGTERM before
# the --exit-when stage finished, normal completion, and random stage mixes.
add_test(NAME launch_exit_codes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR} 17)
set_tests_properties(launch_exit_codes PROPERTIES LABELS integration TIMEOUT 240)
usvt_test_domains(launch_exit_codes 17)

# The shipped lockstep pipeline (no restarts) with one stage SIGKILLed mid-replay: usvt-launch stops and exits 1
# naming the stage, within a bound; a killed tracker leaves a prefix of the undisturbed run's tracks holding every
# frame it published. Domains 18-20, 22-23.
foreach(case IN ITEMS "18;sync" "19;detect" "20;cluster" "22;ingest" "23;track")
  list(GET case 0 domain)
  list(GET case 1 stage)
  add_test(NAME launch_shipped_lockstep_kill_${stage}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shipped_lockstep_fault.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${stage})
  set_tests_properties(launch_shipped_lockstep_kill_${stage} PROPERTIES LABELS integration TIMEOUT 150)
  usvt_test_domains(launch_shipped_lockstep_kill_${stage} ${domain})
endforeach()

# The shipped lockstep pipeline with one stage SIGSTOPped 5 s mid-replay, then SIGCONTed: back-pressure holds the
# others, the run completes (exit 0, no restart) and the tracks equal the undisturbed run's frame for frame (no
# frame lost, none twice); the summary shows no loss. Domains 60-64.
foreach(case IN ITEMS "60;sync" "61;detect" "62;cluster" "63;ingest" "64;track")
  list(GET case 0 domain)
  list(GET case 1 stage)
  add_test(NAME launch_shipped_lockstep_stop_${stage}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shipped_lockstep_fault.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${stage} stop)
  set_tests_properties(launch_shipped_lockstep_stop_${stage} PROPERTIES LABELS integration TIMEOUT 200)
  usvt_test_domains(launch_shipped_lockstep_stop_${stage} ${domain})
endforeach()

# The shipped real-time pipeline with one stage SIGKILLed mid-replay and restarted: the sequence ends, no
# (frame, id) twice, no frame going back, no id handed out again; prints the frames the fault cost. A restarted
# ingest skips what it missed (--wall-epoch-ns); without that flag it replays from frame 1 and the tracker
# refuses the frames going backwards. SIGSTOP 5 s then SIGCONT (no restart): the launcher's summary shows what
# the stopped stage's inputs lost (for ingest: what its readers lost of the burst after SIGCONT), at least as
# many losses as frames missing from the tracks. Domains 24, 29, 30, 10, 53-55, 65-68.
foreach(case IN ITEMS "24;track;shipped" "29;ingest;shipped" "30;ingest;without-epoch" "10;detect;stop"
                      "53;sync;shipped" "54;detect;shipped" "55;cluster;shipped" "65;sync;stop" "66;cluster;stop"
                      "67;ingest;stop" "68;track;stop")
  list(GET case 0 domain)
  list(GET case 1 stage)
  list(GET case 2 variant)
  set(name launch_shipped_realtime_kill_${stage})
  if(variant STREQUAL "stop")
    set(name launch_shipped_realtime_stop_${stage})
  elseif(NOT variant STREQUAL "shipped")
    set(name ${name}_${variant})
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shipped_realtime_fault.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${stage} 300 ${variant})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT 180)
  usvt_test_domains(${name} ${domain})
endforeach()

# The shipped lockstep pipeline with restarts allowed (max_restarts 3) and one stage SIGKILLed mid-replay: the
# run completes (a restarted sync ends the sequence; a restarted tracker resumes and ends it), no (frame, id)
# twice, no id handed out again, and at most MAX frames missing against the undisturbed run (measured: 0 for
# sync, 8 for track). Domains 56-57.
foreach(case IN ITEMS "56;sync;20" "57;track;60")
  list(GET case 0 domain)
  list(GET case 1 stage)
  list(GET case 2 max_missing)
  add_test(NAME launch_lockstep_restart_${stage}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_restart.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${stage} ${max_missing})
  set_tests_properties(launch_lockstep_restart_${stage} PROPERTIES LABELS integration TIMEOUT 180)
  usvt_test_domains(launch_lockstep_restart_${stage} ${domain})
endforeach()

# A played-back run reports its processing latency, not the recording's age: the shipped real-time pipeline
# recorded with usvt-record, its stages without ingest (real time, or lockstep with usvt-play --lockstep) fed by
# usvt-play. Domains 69-70.
foreach(case IN ITEMS "69;realtime" "70;lockstep")
  list(GET case 0 domain)
  list(GET case 1 mode)
  set(name launch_playback_latency)
  if(mode STREQUAL "lockstep")
    set(name launch_playback_latency_lockstep)
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/playback_latency.sh ${CMAKE_BINARY_DIR} ${USVT_SOURCE_DIR}
                   ${domain} ${mode})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT 180)
  usvt_test_domains(${name} ${domain})
endforeach()
