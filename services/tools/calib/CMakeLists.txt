# services/tools/calib: usvt::calib (radar-to-camera extrinsic and time offset estimation, OpenCV PnP) and the
# usvt-calib command-line tool.
add_library(usvt_calib STATIC
  lib/src/detection_tracks.cpp
  lib/src/estimate.cpp
  lib/src/sequence_observations.cpp
  lib/src/target_jackknife.cpp
  lib/src/waterline_refinement.cpp
)
add_library(usvt::calib ALIAS usvt_calib)
target_include_directories(usvt_calib PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_calib PUBLIC usvt::common Eigen3::Eigen PRIVATE usvt::dataset usvt::cluster usvt::geometry usvt::track opencv_core opencv_calib3d
                      usvt::warnings)

add_executable(usvt-calib src/main.cpp)
target_link_libraries(usvt-calib PRIVATE usvt::calib usvt::dataset usvt::geometry usvt::common usvt::runtime CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-calib RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
