# services/sync: usvt::sync, the synchronizer library (pairing, ego pose, radar point projection; no DDS, no
# clock), and usvt-sync, its offline front-end over a dataset directory.
add_library(usvt_sync STATIC
  lib/src/sync_config.cpp
  lib/src/ego_pose.cpp
  lib/src/radar_points.cpp
  lib/src/calibration_source.cpp
  lib/src/synchronizer.cpp
  lib/src/stream_ends.cpp
  lib/src/offline.cpp
)
add_library(usvt::sync ALIAS usvt_sync)
target_include_directories(usvt_sync PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_sync PUBLIC usvt::common usvt::geometry Eigen3::Eigen PRIVATE usvt::dataset usvt::warnings)
set_target_properties(usvt_sync PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(usvt-sync src/main.cpp src/dds_node.cpp)
target_link_libraries(usvt-sync PRIVATE usvt::sync usvt::common usvt::dataset usvt::dds CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-sync RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
