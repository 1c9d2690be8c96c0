# benchmarks: sync (per-frame cost with a 5,000-point scan)
usvt_add_benchmark(usvt_bench_sync SOURCES bench_sync.cpp LIBS usvt::sync usvt::geometry)
