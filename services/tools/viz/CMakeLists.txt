# usvt-viz: pictures of sequences (boxes, projected radar points, bird's-eye view, side by side, video).
# lib/ (usvt::viz) holds the drawing, src/ the command line.
add_library(usvt_viz STATIC lib/src/render.cpp lib/src/radar_uv.cpp)
add_library(usvt::viz ALIAS usvt_viz)
target_include_directories(usvt_viz PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_viz PUBLIC usvt::common usvt::dataset usvt::geometry opencv_core opencv_videoio
                      PRIVATE opencv_imgproc usvt::warnings)

add_executable(usvt-viz src/main.cpp)
target_link_libraries(usvt-viz PRIVATE usvt::viz usvt::dataset usvt::cluster usvt::runtime CLI11::CLI11 opencv_imgcodecs
                      opencv_imgproc usvt::warnings)
install(TARGETS usvt-viz RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
