# usvt::pipeline: the stage libraries composed in one process; usvt-run: its command line.
add_library(usvt_pipeline STATIC lib/src/runner.cpp)
add_library(usvt::pipeline ALIAS usvt_pipeline)
target_include_directories(usvt_pipeline PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_pipeline
  PUBLIC usvt::common usvt::dataset usvt::sync usvt::detect usvt::cluster usvt::track
  PRIVATE usvt::ingest usvt::warnings)

# usvt::offline_radar: usvt-track's offline radar evidence (dataset CSVs, sync pairing/projection,
# clustering), composed here so that no stage includes another.
add_library(usvt_offline_radar STATIC lib/src/offline_radar.cpp)
add_library(usvt::offline_radar ALIAS usvt_offline_radar)
target_include_directories(usvt_offline_radar PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_offline_radar PUBLIC usvt::common usvt::track usvt::sync usvt::cluster
                      PRIVATE usvt::dataset usvt::warnings)

add_executable(usvt-run src/main.cpp)
target_link_libraries(usvt-run PRIVATE usvt::pipeline usvt::runtime CLI11::CLI11 usvt::warnings)
