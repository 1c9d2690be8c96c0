# Unit tests for services/tools/viz.
usvt_add_test(usvt_viz_tests SOURCES viz_test.cpp LIBS usvt::viz opencv_imgcodecs opencv_imgproc opencv_videoio
              LABELS unit)
