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

# DDS domain ids of the tests. Tests run in parallel (ctest -j), and two tests on one domain see each other's
# samples (a tracker fed the other pipeline's frames), so every domain has one owner: a second claim is a
# configure error naming both, and each claim is also a ctest RESOURCE_LOCK, so a test that must share a domain
# is serialised rather than corrupted.
# usvt_claim_domains(<owner> <domain>...): records the claims, sets <out_var> in the caller to the lock names.
function(usvt_claim_domains owner out_var)
  set(locks "")
  foreach(domain IN LISTS ARGN)
    get_property(holder GLOBAL PROPERTY USVT_TEST_DOMAIN_${domain})
    if(holder AND NOT holder STREQUAL owner)
      message(FATAL_ERROR "DDS domain ${domain} is claimed by both '${holder}' and '${owner}' (tests/CMakeLists.txt)")
    endif()
    set_property(GLOBAL PROPERTY USVT_TEST_DOMAIN_${domain} "${owner}")
    list(APPEND locks "dds_domain_${domain}")
  endforeach()
  set(${out_var} "${locks}" PARENT_SCOPE)
endfunction()

# usvt_test_domains(<test> <domain>...): a test added with add_test claims the DDS domains it uses.
function(usvt_test_domains test)
  usvt_claim_domains(${test} locks ${ARGN})
  set_property(TEST ${test} APPEND PROPERTY RESOURCE_LOCK ${locks})
endfunction()

# usvt_add_test(<name> SOURCES ... LIBS ... [LABELS ...] [DOMAINS ...])
# One Catch2 executable; each TEST_CASE becomes its own ctest test so they run in parallel. DOMAINS: the DDS
# domain ids its cases use, claimed for the executable (its cases are written to share them: own topic names).
function(usvt_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS;DOMAINS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE usvt_catch_main usvt::warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE USVT_SOURCE_DIR="${USVT_SOURCE_DIR}"
                             USVT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(ARG_DOMAINS)
    usvt_claim_domains(${name} unused_locks ${ARG_DOMAINS})
  endif()
  catch_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 300)
endfunction()

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(fuzz)
add_subdirectory(systemd)
add_subdirectory(models)
if(USVT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
