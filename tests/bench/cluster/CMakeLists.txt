usvt_add_benchmark(bench_cluster_dbscan SOURCES bench_dbscan.cpp LIBS usvt::cluster usvt::cluster_baselines)

# Quality sweep over eps / min_points (run by hand; figures in docs/cluster.md).
add_executable(usvt-cluster-quality cluster_quality.cpp)
target_link_libraries(usvt-cluster-quality PRIVATE usvt::cluster usvt::dataset CLI11::CLI11 opencv_core
                      opencv_imgproc opencv_imgcodecs usvt::warnings)
