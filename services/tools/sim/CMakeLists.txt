# usvt-sim: waterway scenario simulator. lib/ holds the models (usvt::sim, no DDS); src/ the command-line tool.
add_library(usvt_sim STATIC
  lib/src/scenario.cpp
  lib/src/world.cpp
  lib/src/view.cpp
  lib/src/render.cpp
)
add_library(usvt::sim ALIAS usvt_sim)
target_include_directories(usvt_sim PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_sim
  PUBLIC usvt::common usvt::dataset usvt::geometry Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE usvt::warnings Threads::Threads)
