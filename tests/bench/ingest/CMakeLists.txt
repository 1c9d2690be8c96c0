usvt_add_benchmark(usvt_bench_ingest
  SOURCES bench_replay.cpp
  LIBS usvt::ingest usvt::dataset opencv_core opencv_imgcodecs opencv_imgproc)
# One lockstep (or real-time) subscriber of a replay over DDS, for run_dds_replay_bench.sh.
add_executable(usvt-bench-ingest-subscriber replay_subscriber.cpp)
target_link_libraries(usvt-bench-ingest-subscriber PRIVATE usvt::dds usvt::warnings)
