#pragma once
// Reference DBSCAN variants for benchmarks and cross-checks (usvt::cluster_baselines). Same expansion rule as
// dbscan(); only the neighbour search differs. Not for production: use usvt::cluster::dbscan().

#include "usvt/cluster/dbscan.hpp"

namespace usvt::cluster::baseline {

// O(n^2): every pair's squared distance against eps^2.
[[nodiscard]] DbscanResult dbscan_brute_force(const FeatureMatrix& features, const DbscanParams& params);

// Neighbourhoods from PCL's KdTreeFLANN radius search on the first three features (single precision, as PCL
// stores points): labels can differ from sklearn for pairs within float rounding of eps.
[[nodiscard]] DbscanResult dbscan_pcl_kdtree(const FeatureMatrix& features, const DbscanParams& params);

}  // namespace usvt::cluster::baseline
