#include "usvt/sync/radar_points.hpp"

#include <cmath>

#include "usvt/geometry/angles.hpp"
namespace usvt::sync {

namespace {
using geometry::kDegToRad;

bool finite_point(const RadarPoint& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m) && std::isfinite(p.doppler_mps);
}
}  // namespace

Eigen::Vector3d ego_velocity_in_radar(const PoseEstimate& pose, double radar_yaw_in_body_deg) {
  const Eigen::Vector3d enu(pose.pose.velocity_east_mps, pose.pose.velocity_north_mps,
                            pose.pose.velocity_up_mps);
  const Eigen::Vector3d body = pose.body_to_enu.conjugate() * enu;
  return Eigen::AngleAxisd(-radar_yaw_in_body_deg * kDegToRad, Eigen::Vector3d::UnitZ()) * body;
}

PointStats prepare_radar_points(std::vector<RadarPoint>& points, const Eigen::Vector3d* ego_velocity_radar,
                                const geometry::CameraModel* camera) {
  PointStats stats;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite_point(points[i])) {
      ++stats.non_finite_dropped;
      continue;
    }
    if (kept != i) points[kept] = points[i];
    RadarPoint& p = points[kept++];
    if (ego_velocity_radar != nullptr && (p.flags & kPointHasCompVelocity) == 0) {
      const double range = std::sqrt(double{p.x_m} * p.x_m + double{p.y_m} * p.y_m + double{p.z_m} * p.z_m);
      if (range > 0.0) {
        const double radial = (ego_velocity_radar->x() * p.x_m + ego_velocity_radar->y() * p.y_m +
                               ego_velocity_radar->z() * p.z_m) /
                              range;
        p.comp_velocity_mps = static_cast<float>(p.doppler_mps + radial);
        p.flags = static_cast<std::uint16_t>(p.flags | kPointHasCompVelocity);
        ++stats.comp_velocity_computed;
      }
    }
  }
  points.resize(kept);

  if (camera == nullptr) {
    for (RadarPoint& p : points) {
      p.flags =
          static_cast<std::uint16_t>(p.flags & ~(kPointHasUv | kPointBehindCamera | kPointOutsideImage));
    }
    return stats;
  }
  camera->project_points(points);
  for (const RadarPoint& p : points) {
    if ((p.flags & kPointBehindCamera) != 0) {
      ++stats.behind_camera;
    } else if ((p.flags & kPointOutsideImage) != 0) {
      ++stats.outside_image;
    } else {
      ++stats.in_image;
    }
  }
  return stats;
}

}  // namespace usvt::sync
