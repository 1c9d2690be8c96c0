# unit tests: eval (TrackEval parity on committed fixtures, hand-checkable metric cases, input errors)
usvt_add_test(usvt_eval_tests
  SOURCES fixtures_test.cpp metrics_test.cpp mot_input_test.cpp mot_readers_agree_test.cpp
  LIBS usvt::eval usvt::track_process
  LABELS unit)

# The command line end to end on a committed fixture: table, JSON and CSV are written.
add_test(NAME usvt_eval_cli_writes_json_and_csv
         COMMAND ${CMAKE_COMMAND} -DEVAL=$<TARGET_FILE:usvt-eval> -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_out -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
set_tests_properties(usvt_eval_cli_writes_json_and_csv PROPERTIES LABELS unit TIMEOUT 120)
