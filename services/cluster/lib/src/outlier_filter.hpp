#pragma once
// Internal: PCL statistical outlier removal behind a PCL-free interface.

#include <cstdint>
#include <vector>

#include "usvt/cluster/cluster_config.hpp"

namespace usvt::cluster::detail {

// Returns keep[i] for the points (x, y, z) given as n x 3 floats. Fewer than mean_k + 1 points: all kept.
std::vector<std::uint8_t> statistical_outlier_keep(const std::vector<float>& xyz,
                                                   const OutlierFilterConfig& config);

}  // namespace usvt::cluster::detail
