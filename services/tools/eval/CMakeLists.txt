# usvt-eval: TrackEval-exact tracking metrics and COCO-style detection mAP. The algorithm lives in usvt::eval
# (lib/), the executable is a thin command line around it.
add_library(usvt_eval STATIC
  lib/src/mot_input.cpp
  lib/src/trackeval.cpp
  lib/src/detection.cpp
  lib/src/report.cpp
)
add_library(usvt::eval ALIAS usvt_eval)
target_include_directories(usvt_eval PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_eval PUBLIC usvt::common usvt::geometry PRIVATE usvt::dataset usvt::warnings)
# Keep a*b+c as two roundings, as numpy computes it (parity with TrackEval to the last bit).
target_compile_options(usvt_eval PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
set_target_properties(usvt_eval PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(usvt-eval src/main.cpp)
target_link_libraries(usvt-eval PRIVATE usvt::eval usvt::common usvt::runtime CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
