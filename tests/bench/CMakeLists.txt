# Google Benchmark executables: usvt_add_benchmark(<name> SOURCES ... LIBS ...). Run by hand, never by ctest;
# figures go to docs/performance.md with the command that produced them.
function(usvt_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark usvt::warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE USVT_SOURCE_DIR="${USVT_SOURCE_DIR}")
endfunction()
add_subdirectory(dds)
add_subdirectory(ingest)
add_subdirectory(eval)
add_subdirectory(cluster)
add_subdirectory(dataset)
add_subdirectory(sync)
