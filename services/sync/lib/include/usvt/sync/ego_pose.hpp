#pragma once
// Ego pose at a camera frame time from GPS fixes and IMU samples.
//
// Frames: the body frame is x forward, y left, z up (FLU); the radar frame is the body frame turned by
// SyncConfig::radar_yaw_in_body_deg about z. The world frame is a local ENU (east, north, up) tangent frame
// anchored at the first valid GPS fix (WGS-84 -> ECEF -> ENU). Attitude: yaw = heading clockwise from north,
// pitch positive nose up, roll positive starboard (right) down; body -> ENU = Rz(90 deg - yaw) Ry(-pitch)
// Rx(roll).

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "usvt/geometry/geodesy.hpp"
#include "usvt/sync/sync_config.hpp"
#include "usvt/types/perception.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::sync {

// Geodesy lives in usvt::geometry (geodesy.hpp); the names stay available here.
using geometry::geodetic_to_ecef;
using geometry::LocalEnuFrame;

// Attitude angles [deg] <-> rotation body (FLU) -> ENU, convention above.
Eigen::Quaterniond attitude_to_quaternion(double yaw_deg, double pitch_deg, double roll_deg);
void quaternion_to_attitude(const Eigen::Quaterniond& body_to_enu, double& yaw_deg, double& pitch_deg,
                            double& roll_deg);
double wrap_0_360(double angle_deg);
// Signed shortest difference a - b in (-180, 180] [deg].
double angle_difference_deg(double a_deg, double b_deg);

struct PoseEstimate {
  EgoPose pose;
  bool extrapolated = false;  // some valid part came from outside the span of its samples (or across a gap)
  Eigen::Quaterniond body_to_enu = Eigen::Quaterniond::Identity();  // valid when pose.attitude_valid
  bool velocity_valid = false;
};

// Time-sorted GPS and IMU buffers and the interpolation over them. Pushing keeps the buffers sorted;
// duplicate and stream-order bookkeeping is the Synchronizer's.
class EgoPoseEstimator {
 public:
  explicit EgoPoseEstimator(const SyncConfig& config);

  // False (sample ignored) for an invalid fix (valid flag false or non-finite lat/lon/alt).
  bool add_gps(const GpsFix& fix);
  // False for non-finite angles.
  bool add_imu(const ImuSample& sample);
  [[nodiscard]] bool has_gps_stamp(std::int64_t stamp_ns) const;
  [[nodiscard]] bool has_imu_stamp(std::int64_t stamp_ns) const;

  // Pose at `stamp_ns`: position linearly interpolated between the bracketing fixes, attitude slerped between
  // the bracketing IMU samples, velocity per SyncConfig::velocity_source. Outside the sample span (or across
  // a gap > max_interpolation_gap) values are extrapolated up to max_extrapolation and flagged; beyond, the
  // part is invalid.
  [[nodiscard]] PoseEstimate estimate(std::int64_t stamp_ns) const;

  // Drops samples no frame at or after `stamp_ns` can need (keeps the last one before it, and the GPS
  // velocity window).
  void prune_before(std::int64_t stamp_ns);
  void clear_gps();
  void clear_imu();
  // New sequence: clears both buffers and the ENU anchor.
  void reset();

  [[nodiscard]] std::size_t gps_size() const { return gps_.size(); }
  [[nodiscard]] std::size_t imu_size() const { return imu_.size(); }
  [[nodiscard]] const std::optional<LocalEnuFrame>& anchor() const { return anchor_; }

 private:
  struct GpsSample {
    std::int64_t stamp_ns = 0;
    Eigen::Vector3d enu_m = Eigen::Vector3d::Zero();
    double speed_mps = 0.0;
    double course_deg = 0.0;
  };
  struct ImuEntry {
    std::int64_t stamp_ns = 0;
    Eigen::Quaterniond body_to_enu = Eigen::Quaterniond::Identity();
    Eigen::Vector3d body_velocity_mps = Eigen::Vector3d::Zero();
    Eigen::Vector3d body_rate_radps = Eigen::Vector3d::Zero();
    bool rate_valid = false;
  };

  bool estimate_attitude(std::int64_t stamp_ns, PoseEstimate& out) const;
  bool estimate_velocity(std::int64_t stamp_ns, PoseEstimate& out, Eigen::Vector3d& velocity) const;
  bool estimate_position(std::int64_t stamp_ns, const Eigen::Vector3d* velocity, PoseEstimate& out) const;

  SyncConfig config_;
  std::optional<LocalEnuFrame> anchor_;
  std::vector<GpsSample> gps_;
  std::vector<ImuEntry> imu_;
};

}  // namespace usvt::sync
