# services/track: usvt::track (the tracker library, no DDS) and usvt-track (offline tracker executable).
add_library(usvt_track STATIC
  lib/src/kalman.cpp
  lib/src/rcm.cpp
  lib/src/fusion.cpp
  lib/src/world_state.cpp
  lib/src/core.cpp
  lib/src/config.cpp
  lib/src/two_stage_tracker.cpp
  lib/src/sort_tracker.cpp
  lib/src/tracker.cpp
  lib/src/cmc.cpp
  lib/src/frame_join.cpp
)
add_library(usvt::track ALIAS usvt_track)
target_include_directories(usvt_track PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_track PUBLIC usvt::common usvt::geometry Eigen3::Eigen PRIVATE usvt::warnings)
set_target_properties(usvt_track PROPERTIES POSITION_INDEPENDENT_CODE ON)

# usvt::track_process: the tracker process's own pieces that need no DDS (the offline det.txt reader, the
# tracks and state files and their persistence with health counters, the frame order guard).
add_library(usvt_track_process STATIC src/det_file.cpp src/tracker_files.cpp src/persistence.cpp
            src/frame_order.cpp)
add_library(usvt::track_process ALIAS usvt_track_process)
target_include_directories(usvt_track_process PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(usvt_track_process PUBLIC usvt::common usvt::dataset usvt::runtime usvt::track
                      PRIVATE usvt::warnings)

add_executable(usvt-track src/main.cpp src/dds_node.cpp)
target_link_libraries(usvt-track PRIVATE usvt::dds usvt::dataset usvt::track usvt::offline_radar
                      usvt::track_process CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-track RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
