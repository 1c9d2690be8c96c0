# services/cluster: usvt::cluster (DBSCAN, pre-filters, per-cluster features; no DDS) and usvt-cluster (offline
# CLI; the DDS process is added beside it). PCL is found here and used only inside the library sources.
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters)

add_library(usvt_cluster STATIC
  lib/src/dbscan.cpp
  lib/src/sklearn_kd_tree.cpp
)
add_library(usvt::cluster ALIAS usvt_cluster)
target_include_directories(usvt_cluster PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/lib/include")
target_link_libraries(usvt_cluster PUBLIC usvt::common PRIVATE usvt::warnings)
# sklearn parity depends on plain IEEE double arithmetic: no fused multiply-add contraction.
target_compile_options(usvt_cluster PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
set_target_properties(usvt_cluster PROPERTIES POSITION_INDEPENDENT_CODE ON)
