#pragma once
// Radar-to-camera extrinsic and radar-camera time offset from a sequence (intrinsics and distortion known).
//
// Correspondences: per target instance, the centroid of its radar points in each scan (radar frame, radar
// clock) and the centre of its image box in each camera frame (camera clock). For a candidate offset d (radar
// stamp + d = camera stamp) the instance's centroid track is interpolated linearly to each box's time - d,
// which gives 3D-2D pairs. The extrinsic for d is PnP (RANSAC with EPnP, then Levenberg-Marquardt on the
// inliers, OpenCV), and d is found by a coarse grid search over [min, max] followed by a golden-section
// refinement, minimising the truncated mean squared reprojection error over all pairs.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "usvt/common/status.hpp"
#include "usvt/types/calibration.hpp"

namespace usvt::calib {

struct RadarObservation {
  std::int64_t stamp_ns = 0;  // radar clock
  int instance = -1;
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  // radar frame
  int points = 0;
};

struct ImageObservation {
  std::int64_t stamp_ns = 0;  // camera clock
  int instance = -1;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
};

struct EstimationConfig {
  std::int64_t offset_min_ns = -200'000'000;
  std::int64_t offset_max_ns = 200'000'000;
  std::int64_t coarse_step_ns = 5'000'000;
  std::int64_t fine_resolution_ns = 100'000;            // golden section stops at this bracket width
  std::int64_t max_interpolation_gap_ns = 200'000'000;  // radar observations further apart are not bridged
  double inlier_threshold_px = 8.0;                     // RANSAC threshold and truncation of the cost
  int ransac_iterations = 500;
  std::size_t min_correspondences = 12;
};

struct OffsetCost {
  std::int64_t offset_ns = 0;
  double cost_px2 = 0.0;
  std::size_t correspondences = 0;
};

struct Estimate {
  std::array<double, 16> radar_to_camera{};  // row-major 4x4
  std::int64_t time_offset_ns = 0;           // Calibration::radar_time_offset_ns convention
  std::size_t correspondences = 0;
  std::size_t inliers = 0;
  double rms_reprojection_px = 0.0;      // over the inliers
  double median_reprojection_px = 0.0;   // over all pairs
  std::vector<OffsetCost> offset_curve;  // the coarse search
};

// The 3D-2D pairs for an offset (exposed for tests and reports).
struct Correspondences {
  std::vector<Eigen::Vector3d> radar_m;
  std::vector<Eigen::Vector2d> image_px;
};
Correspondences correspondences_at(const std::vector<RadarObservation>& radar,
                                   const std::vector<ImageObservation>& image, std::int64_t offset_ns,
                                   std::int64_t max_interpolation_gap_ns);

// `intrinsics` supplies K, distortion and image size (its extrinsic and offset are ignored).
// kInvalidArgument for a bad config or intrinsics; kNotFound when fewer than min_correspondences pairs exist
// at every offset; kInternal when PnP fails.
[[nodiscard]] Expected<Estimate> estimate(const std::vector<RadarObservation>& radar,
                                          const std::vector<ImageObservation>& image,
                                          const Calibration& intrinsics, const EstimationConfig& config);

// Rotation angle [deg] and translation distance [m] between two radar-to-camera transforms.
std::pair<double, double> extrinsic_difference(const std::array<double, 16>& a,
                                               const std::array<double, 16>& b);

}  // namespace usvt::calib
