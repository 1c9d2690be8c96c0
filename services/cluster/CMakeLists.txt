# services/cluster: usvt::cluster (DBSCAN, pre-filters, per-cluster features; no DDS) and usvt-cluster (offline
# CLI; the DDS process is added beside it). PCL is found here and used only inside library sources.
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters)
include(UsvtSysroot)
usvt_map_into_sysroot(flann::flann_cpp flann::flann_cpp_s flann::flann flann::flann_s)

add_library(usvt_cluster STATIC
  lib/src/dbscan.cpp
  lib/src/sklearn_kd_tree.cpp
  lib/src/cluster_config.cpp
  lib/src/clusterer.cpp
  lib/src/features.cpp
  lib/src/outlier_filter.cpp
)
add_library(usvt::cluster ALIAS usvt_cluster)
target_include_directories(usvt_cluster PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_include_directories(usvt_cluster SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(usvt_cluster PUBLIC usvt::common PRIVATE usvt::geometry ${PCL_LIBRARIES} usvt::warnings)
# sklearn parity depends on plain IEEE double arithmetic: no fused multiply-add contraction.
target_compile_options(usvt_cluster PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
set_target_properties(usvt_cluster PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Reference variants (brute force, PCL KdTree neighbourhoods) for the benchmark and cross-checks.
add_library(usvt_cluster_baselines STATIC lib/src/baselines.cpp)
add_library(usvt::cluster_baselines ALIAS usvt_cluster_baselines)
target_include_directories(usvt_cluster_baselines SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(usvt_cluster_baselines PUBLIC usvt::cluster PRIVATE ${PCL_LIBRARIES} usvt::warnings)

add_executable(usvt-cluster src/main.cpp src/offline_mode.cpp src/dds_node.cpp)
target_link_libraries(usvt-cluster PRIVATE usvt::dds usvt::cluster usvt::dataset usvt::common CLI11::CLI11 usvt::warnings)
install(TARGETS usvt-cluster RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
