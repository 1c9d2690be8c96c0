# usvt-bench: the paper's Tables III/IV on the simulated suite. lib/ (usvt::bench) runs the pipeline, the
# evaluation and the report in process; src/ is the command line.
add_library(usvt_bench STATIC
  lib/src/conditions.cpp
  lib/src/scoring.cpp
  lib/src/radar_error.cpp
  lib/src/bench.cpp
  lib/src/report.cpp
)
add_library(usvt::bench ALIAS usvt_bench)
target_include_directories(usvt_bench PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_bench
  PUBLIC usvt::common usvt::dataset usvt::sim usvt::eval usvt::pipeline
  PRIVATE usvt::detect usvt::warnings opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)

add_executable(usvt-bench src/main.cpp)
target_link_libraries(usvt-bench PRIVATE usvt::bench usvt::runtime CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
