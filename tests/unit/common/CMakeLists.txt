usvt_add_test(usvt_common_tests
  SOURCES config_test.cpp
  LIBS usvt::common
  LABELS unit)

# --version of every executable and --help of the stage executables, run as processes.
set(usvt_cli_tools usvt-ingest usvt-sensor-send usvt-sync usvt-detect usvt-cluster usvt-track usvt-sim usvt-eval
    usvt-bench usvt-spy usvt-record usvt-play usvt-viz usvt-run usvt-launch usvt-calib)
set(usvt_cli_lines "")
set(usvt_cli_present "")
foreach(tool IN LISTS usvt_cli_tools)
  if(TARGET ${tool})
    string(APPEND usvt_cli_lines "${tool} $<TARGET_FILE:${tool}>\n")
    list(APPEND usvt_cli_present ${tool})
  endif()
endforeach()
file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/cli_tools.txt" CONTENT "${usvt_cli_lines}")
usvt_add_test(usvt_cli_tests SOURCES cli_test.cpp LIBS usvt::common LABELS unit)
target_compile_definitions(usvt_cli_tests PRIVATE USVT_TOOLS_FILE="${CMAKE_CURRENT_BINARY_DIR}/cli_tools.txt"
                           USVT_EXPECTED_VERSION="${PROJECT_VERSION}")
add_dependencies(usvt_cli_tests ${usvt_cli_present})
