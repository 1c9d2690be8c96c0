# unit tests: geometry
usvt_add_test(usvt_geometry_assignment_tests SOURCES assignment_test.cpp LIBS usvt::geometry LABELS unit)

# Exact comparison with scipy.optimize.linear_sum_assignment on random tie-heavy matrices.
# Needs a Python 3 with numpy and scipy; the test reports SKIP (exit 77) when none is found.
add_executable(usvt_lsap_stdin_solver lsap_stdin_solver.cpp)
target_link_libraries(usvt_lsap_stdin_solver PRIVATE usvt::geometry usvt::warnings)
if(NOT USVT_SCIPY_PYTHON)
  find_package(Python3 COMPONENTS Interpreter QUIET)
  set(_usvt_python_candidates "")
  if(Python3_EXECUTABLE)
    list(APPEND _usvt_python_candidates "${Python3_EXECUTABLE}")
  endif()
  find_program(_usvt_system_python3 NAMES python3 PATHS /usr/bin /usr/local/bin NO_DEFAULT_PATH)
  if(_usvt_system_python3)
    list(APPEND _usvt_python_candidates "${_usvt_system_python3}")
  endif()
  foreach(_candidate IN LISTS _usvt_python_candidates)
    execute_process(COMMAND "${_candidate}" -c "import numpy, scipy.optimize" RESULT_VARIABLE _usvt_scipy_rc
                    OUTPUT_QUIET ERROR_QUIET)
    if(_usvt_scipy_rc EQUAL 0)
      set(USVT_SCIPY_PYTHON "${_candidate}" CACHE FILEPATH "Python 3 with numpy and scipy, for reference tests")
      break()
    endif()
  endforeach()
endif()
if(USVT_SCIPY_PYTHON)
  add_test(NAME usvt_geometry_assignment_vs_scipy
           COMMAND "${USVT_SCIPY_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/lsap_vs_scipy.py"
                   $<TARGET_FILE:usvt_lsap_stdin_solver> 5000)
else()
  add_test(NAME usvt_geometry_assignment_vs_scipy
           COMMAND ${CMAKE_COMMAND} -E echo "SKIP: no Python 3 with numpy and scipy found")
  set_tests_properties(usvt_geometry_assignment_vs_scipy PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
set_tests_properties(usvt_geometry_assignment_vs_scipy PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)
