#include "usvt/cluster/baselines.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <vector>

namespace usvt::cluster::baseline {
namespace {

template <typename Neighbours>
DbscanResult run(std::size_t n, const DbscanParams& params, Neighbours&& neighbours) {
  DbscanResult result;
  result.labels.assign(n, -1);
  result.core.assign(n, 0);
  std::vector<std::uint32_t> found;
  for (std::size_t i = 0; i < n; ++i) {
    found.clear();
    neighbours(static_cast<std::uint32_t>(i), found);
    result.core[i] = found.size() >= params.min_samples ? 1 : 0;
  }
  std::vector<std::uint32_t> stack;
  int next = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (result.labels[seed] != -1 || result.core[seed] == 0) continue;
    const int label = next++;
    result.labels[seed] = label;
    stack.push_back(static_cast<std::uint32_t>(seed));
    while (!stack.empty()) {
      const std::uint32_t p = stack.back();
      stack.pop_back();
      found.clear();
      neighbours(p, found);
      for (const std::uint32_t q : found) {
        if (result.labels[q] != -1) continue;
        result.labels[q] = label;
        if (result.core[q] != 0) stack.push_back(q);
      }
    }
  }
  result.num_clusters = next;
  return result;
}

}  // namespace

DbscanResult dbscan_brute_force(const FeatureMatrix& f, const DbscanParams& params) {
  const std::size_t n = f.rows();
  const double radius_sq = params.eps * params.eps;
  return run(n, params, [&](std::uint32_t i, std::vector<std::uint32_t>& out) {
    const double* a = f.row(i);
    for (std::size_t j = 0; j < n; ++j) {
      const double* b = f.row(j);
      double sum = 0.0;
      for (std::size_t k = 0; k < f.dims; ++k) {
        const double d = a[k] - b[k];
        sum += d * d;
      }
      if (sum <= radius_sq) out.push_back(static_cast<std::uint32_t>(j));
    }
  });
}

DbscanResult dbscan_pcl_kdtree(const FeatureMatrix& f, const DbscanParams& params) {
  const std::size_t n = f.rows();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*cloud)[i].x = static_cast<float>(f.row(i)[0]);
    (*cloud)[i].y = static_cast<float>(f.dims > 1 ? f.row(i)[1] : 0.0);
    (*cloud)[i].z = static_cast<float>(f.dims > 2 ? f.row(i)[2] : 0.0);
  }
  DbscanResult empty;
  if (n == 0) return empty;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);  // unsorted results
  tree.setInputCloud(cloud);
  std::vector<int> indices;
  std::vector<float> sqr_distances;
  return run(n, params, [&](std::uint32_t i, std::vector<std::uint32_t>& out) {
    tree.radiusSearch((*cloud)[i], params.eps, indices, sqr_distances);
    for (const int j : indices)
      out.push_back(static_cast<std::uint32_t>(j));
  });
}

}  // namespace usvt::cluster::baseline
