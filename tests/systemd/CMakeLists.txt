add_test(NAME systemd_units_verify COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/verify_units.sh" "${USVT_SOURCE_DIR}")
set_tests_properties(systemd_units_verify PROPERTIES LABELS "deploy" TIMEOUT 120)
