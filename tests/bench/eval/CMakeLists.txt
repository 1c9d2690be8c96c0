# Benchmarks of usvt::eval (TrackEval-exact metrics) and the scipy-exact assignment solver.
usvt_add_benchmark(usvt_eval_bench SOURCES eval_bench.cpp LIBS usvt::eval usvt::geometry)
