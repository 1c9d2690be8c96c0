#pragma once
// Pinhole camera with OpenCV's 5-parameter distortion (k1, k2, p1, p2, k3) and the radar -> camera extrinsic.
// Same model as cv::projectPoints: for a camera-frame point (X, Y, Z), x = X/Z, y = Y/Z, r2 = x^2 + y^2,
//   x' = x (1 + k1 r2 + k2 r2^2 + k3 r2^3) + 2 p1 x y + p2 (r2 + 2 x^2)
//   y' = y (1 + k1 r2 + k2 r2^2 + k3 r2^3) + p1 (r2 + 2 y^2) + 2 p2 x y
//   u = fx x' + s y' + cx,  v = fy y' + cy.
// The polynomial folds back far outside the field of view, so points whose undistorted radius exceeds that of
// the image corners by more than `fold_margin` are flagged outside-image without being distorted
// (cv::projectPoints would place some of them inside the image).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "usvt/common/status.hpp"
#include "usvt/types/calibration.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::geometry {

struct Projection {
  double u_px = 0.0;
  double v_px = 0.0;
  double depth_m = 0.0;        // camera-frame Z
  bool behind_camera = false;  // depth <= min depth: u, v not computed (0)
  bool outside_image = false;  // not within [0, width) x [0, height) (never set when the image size is 0)
  [[nodiscard]] bool in_image() const { return !behind_camera && !outside_image; }
};

class CameraModel {
 public:
  // kInvalidArgument when fx or fy is not > 0, K's last row is not (0, 0, 1), or the extrinsic's last row is
  // not (0, 0, 0, 1) (each named).
  static Expected<CameraModel> from_calibration(const Calibration& calib);

  [[nodiscard]] Projection project_radar_point(const Eigen::Vector3d& radar_point_m) const;
  [[nodiscard]] Projection project_camera_point(const Eigen::Vector3d& camera_point_m) const;
  [[nodiscard]] Eigen::Vector3d radar_to_camera(const Eigen::Vector3d& radar_point_m) const;

  // Normalised undistorted (x, y) -> distorted pixel, and back. undistort_pixel iterates like
  // cv::undistortPoints (fixed point, 20 iterations); accurate inside the image.
  [[nodiscard]] Eigen::Vector2d distort_normalized(const Eigen::Vector2d& xy) const;
  [[nodiscard]] Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& uv_px) const;  // -> normalised (x, y)
  // Undistorted pixel (same K, no distortion) of a distorted pixel.
  [[nodiscard]] Eigen::Vector2d undistort_to_pixel(const Eigen::Vector2d& uv_px) const;

  // Fills u_px, v_px of every point and sets/clears kPointHasUv, kPointBehindCamera, kPointOutsideImage.
  // Behind-camera points keep u = v = 0; outside-image points keep their (off-image) u, v and kPointHasUv.
  void project_points(std::vector<RadarPoint>& points) const;

  [[nodiscard]] const Calibration& calibration() const { return calib_; }
  [[nodiscard]] const Eigen::Matrix3d& camera_matrix() const { return k_; }
  [[nodiscard]] const Eigen::Matrix4d& radar_to_camera_matrix() const { return t_; }

  // Points closer than this in front of the camera count as behind [m].
  static constexpr double kMinDepthM = 1e-6;
  // Allowed undistorted radius beyond the image corners' before a point is called outside unchecked.
  static constexpr double kFoldMargin = 1.5;

 private:
  explicit CameraModel(const Calibration& calib);

  Calibration calib_;
  Eigen::Matrix3d k_;
  Eigen::Matrix4d t_;
  bool has_distortion_ = false;
  double max_radius2_ = 0.0;  // squared undistorted radius limit; 0 = no limit
};

}  // namespace usvt::geometry
