add_test(NAME systemd_units_verify COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/verify_units.sh" "${USVT_SOURCE_DIR}")
set_tests_properties(systemd_units_verify PROPERTIES LABELS "deploy" TIMEOUT 120)
# The units under a real systemd: PID 1 of a systemd-nspawn container (needs root and systemd-container; skips
# with the reason otherwise). Installs with deploy/install-systemd, checks READY, restart after SIGKILL, the
# watchdog's restart of a stopped stage and the journal.
add_test(NAME systemd_units_boot COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/boot_units.sh" "${CMAKE_BINARY_DIR}"
                                         "${USVT_SOURCE_DIR}")
set_tests_properties(systemd_units_boot PROPERTIES LABELS "deploy" TIMEOUT 300 SKIP_RETURN_CODE 77)
# The runtime's watchdog pings with a stand-in NOTIFY_SOCKET (no systemd needed): they follow the main loop's
# heartbeats, stop while it is stuck and resume.
usvt_add_test(usvt_systemd_watchdog_tests SOURCES watchdog_test.cpp LIBS usvt::runtime LABELS unit)
