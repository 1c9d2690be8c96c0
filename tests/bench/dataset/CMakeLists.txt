usvt_add_benchmark(usvt_bench_dataset SOURCES dataset_bench.cpp LIBS usvt::dataset)
