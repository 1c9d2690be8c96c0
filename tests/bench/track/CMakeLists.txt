# Tracker time per frame: 10 / 20 / 100 / 1000 objects, every tracker, with and without RCM.
usvt_add_benchmark(usvt_track_bench SOURCES bench_trackers.cpp LIBS usvt::track)
