usvt_add_benchmark(usvt_bench_ingest
  SOURCES bench_replay.cpp
  LIBS usvt::ingest usvt::dataset opencv_core opencv_imgcodecs opencv_imgproc)
