# Unit tests for services/tools/viz.
usvt_add_test(usvt_viz_tests SOURCES viz_test.cpp LIBS usvt::viz opencv_imgcodecs opencv_imgproc opencv_videoio
              LABELS unit)
target_compile_definitions(usvt_viz_tests PRIVATE USVT_VIZ_EXE="$<TARGET_FILE:usvt-viz>"
                           USVT_SIM_EXE="$<TARGET_FILE:usvt-sim>")
add_dependencies(usvt_viz_tests usvt-viz usvt-sim)
