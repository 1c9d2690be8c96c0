include(Catch)

# Catch2's main, compiled once.
add_library(usvt_catch_main STATIC catch_main.cpp)
target_link_libraries(usvt_catch_main PUBLIC Catch2::Catch2)

# Helpers shared by tests (loopback config, generators, child processes).
add_library(usvt_test_support STATIC support/test_support.cpp)
target_include_directories(usvt_test_support PUBLIC support)
target_link_libraries(usvt_test_support PUBLIC usvt::common PRIVATE usvt::warnings)
target_compile_definitions(usvt_test_support PRIVATE USVT_SOURCE_DIR="${USVT_SOURCE_DIR}"
                           USVT_BINARY_DIR="${CMAKE_BINARY_DIR}")

# usvt_add_test(<name> SOURCES ... LIBS ... [LABELS ...])
# One Catch2 executable; each TEST_CASE becomes its own ctest test so they run in parallel.
function(usvt_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE usvt_catch_main usvt::warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE USVT_SOURCE_DIR="${USVT_SOURCE_DIR}"
                             USVT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  catch_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 300)
endfunction()

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(fuzz)
add_subdirectory(systemd)
if(USVT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
