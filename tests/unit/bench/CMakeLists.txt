# Unit tests for services/tools/bench.
usvt_add_test(usvt_bench_tests SOURCES bench_test.cpp LIBS usvt::bench usvt::sim usvt::eval opencv_imgcodecs
              LABELS unit)
