# Unit tests for services/tools/bench.
usvt_add_test(usvt_bench_tests SOURCES bench_test.cpp radar_error_test.cpp LIBS usvt::bench usvt::sim usvt::eval opencv_imgcodecs
              LABELS unit)
# Fusion against camera-only on one simulated heavy-droplet sequence (docs/fusion.md). Label slow: a whole
# 20 s sequence through the pipeline four times, over the timeout in a Debug sanitizer build.
usvt_add_test(usvt_fusion_gain_tests SOURCES fusion_gain_test.cpp LIBS usvt::bench usvt::sim LABELS slow)
