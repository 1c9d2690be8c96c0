#pragma once
// The per-point work on a paired radar scan: drop non-finite points, fill comp_velocity from doppler and the
// ego velocity where the data lacks it, project every point into the image.

#include <cstdint>
#include <vector>

#include "usvt/geometry/camera_model.hpp"
#include "usvt/sync/ego_pose.hpp"
#include "usvt/sync/sync_config.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::sync {

struct PointStats {
  std::uint32_t non_finite_dropped = 0;  // x, y, z or doppler not finite
  std::uint32_t comp_velocity_computed = 0;
  std::uint32_t in_image = 0;
  std::uint32_t behind_camera = 0;
  std::uint32_t outside_image = 0;
};

// Ego velocity in the radar frame [m/s] from the ENU velocity and the attitude; radar = body turned by
// radar_yaw_in_body_deg about z.
Eigen::Vector3d ego_velocity_in_radar(const PoseEstimate& pose, double radar_yaw_in_body_deg);

// comp = doppler + v_ego . p / |p| (doppler positive away from the radar, so a static target gets 0). Only
// points without kPointHasCompVelocity, and only when `ego_velocity_radar` is given; those get the flag.
// `camera` may be null: the points are then left unprojected (kPointHasUv cleared).
PointStats prepare_radar_points(std::vector<RadarPoint>& points, const Eigen::Vector3d* ego_velocity_radar,
                                const geometry::CameraModel* camera);

}  // namespace usvt::sync
