# usvt-sim: waterway scenario simulator. lib/ holds the models (usvt::sim, no DDS); src/ the command-line tool.
add_library(usvt_sim STATIC
  lib/src/scenario.cpp
  lib/src/world.cpp
  lib/src/view.cpp
  lib/src/render.cpp
  lib/src/radar_model.cpp
  lib/src/nav_model.cpp
  lib/src/detection_model.cpp
  lib/src/generator.cpp
  lib/src/stats.cpp
  lib/src/failures.cpp
)
add_library(usvt::sim ALIAS usvt_sim)
target_include_directories(usvt_sim PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_sim
  PUBLIC usvt::common usvt::dataset usvt::geometry Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE usvt::viz usvt::warnings Threads::Threads)

add_executable(usvt-sim src/main.cpp)
target_link_libraries(usvt-sim PRIVATE usvt::sim usvt::runtime CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
