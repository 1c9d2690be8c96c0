# usvt::pipeline: the stage libraries composed in one process; usvt-run: its command line.
add_library(usvt_pipeline STATIC lib/src/runner.cpp)
add_library(usvt::pipeline ALIAS usvt_pipeline)
target_include_directories(usvt_pipeline PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_pipeline
  PUBLIC usvt::common usvt::dataset usvt::sync usvt::detect usvt::cluster usvt::track
  PRIVATE usvt::ingest usvt::warnings)

add_executable(usvt-run src/main.cpp)
target_link_libraries(usvt-run PRIVATE usvt::pipeline usvt::runtime CLI11::CLI11 usvt::warnings)
