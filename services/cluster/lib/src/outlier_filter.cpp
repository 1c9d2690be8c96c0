#include "outlier_filter.hpp"

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace usvt::cluster::detail {

std::vector<std::uint8_t> statistical_outlier_keep(const std::vector<float>& xyz,
                                                   const OutlierFilterConfig& config) {
  const std::size_t n = xyz.size() / 3;
  std::vector<std::uint8_t> keep(n, 1);
  if (n < static_cast<std::size_t>(config.mean_k) + 1) return keep;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*cloud)[i].x = xyz[3 * i];
    (*cloud)[i].y = xyz[3 * i + 1];
    (*cloud)[i].z = xyz[3 * i + 2];
  }
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor(true);  // true: keep the removed indices
  sor.setInputCloud(cloud);
  sor.setMeanK(config.mean_k);
  sor.setStddevMulThresh(config.stddev_mul);
  pcl::PointCloud<pcl::PointXYZ> kept;
  sor.filter(kept);
  for (const int removed : *sor.getRemovedIndices())
    keep[static_cast<std::size_t>(removed)] = 0;
  return keep;
}

}  // namespace usvt::cluster::detail
