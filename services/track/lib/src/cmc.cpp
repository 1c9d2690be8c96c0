#include "usvt/track/cmc.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace usvt::track {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool finite_attitude(const EgoPose& pose) {
  return std::isfinite(pose.yaw_deg) && std::isfinite(pose.pitch_deg) && std::isfinite(pose.roll_deg);
}

Status bad_calibration(const Calibration& c, const std::string& what) {
  return error(StatusCode::kInvalidArgument, "camera motion from attitude: calibration " +
                                                 (c.source.empty() ? std::string("(unnamed)") : c.source) +
                                                 ": " + what);
}

}  // namespace

Expected<CameraRotationModel> camera_rotation_model(const Calibration& c, double radar_yaw_in_body_deg) {
  CameraRotationModel model;
  if (c.image_width_px == 0 || c.image_height_px == 0) return bad_calibration(c, "image size is zero");
  if (!std::isfinite(radar_yaw_in_body_deg)) return bad_calibration(c, "radar_yaw_in_body_deg not finite");
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      model.intrinsics(r, k) = c.camera_matrix[static_cast<std::size_t>(r * 3 + k)];
      model.body_to_camera(r, k) = c.radar_to_camera[static_cast<std::size_t>(r * 4 + k)];
    }
  }
  const Eigen::Matrix3d& k = model.intrinsics;
  if (!k.allFinite() || !(k(0, 0) > 0.0) || !(k(1, 1) > 0.0) || k(1, 0) != 0.0 || k(2, 0) != 0.0 ||
      k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    return bad_calibration(c, "camera_matrix is not a pinhole K (positive fx, fy; last row 0 0 1)");
  }
  const Eigen::Matrix3d& rc = model.body_to_camera;
  if (!rc.allFinite() || !(rc.transpose() * rc).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      std::abs(rc.determinant() - 1.0) > 1e-6) {
    return bad_calibration(c, "radar_to_camera rotation block is not a rotation");
  }
  // Radar frame = body turned by the yaw about z: v_radar = Rz(-yaw) v_body.
  const Eigen::Matrix3d body_to_radar =
      Eigen::AngleAxisd(-radar_yaw_in_body_deg * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  model.body_to_camera = rc * body_to_radar;
  model.width_px = static_cast<int>(c.image_width_px);
  model.height_px = static_cast<int>(c.image_height_px);
  return model;
}

Eigen::Matrix3d attitude_rotation(double yaw_deg, double pitch_deg, double roll_deg) {
  return (Eigen::AngleAxisd(-yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-pitch_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kDegToRad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d camera_rotation_between(const Eigen::Matrix3d& body_to_camera, const EgoPose& previous,
                                        const EgoPose& current) {
  const Eigen::Matrix3d level_from_previous =
      attitude_rotation(previous.yaw_deg, previous.pitch_deg, previous.roll_deg);
  const Eigen::Matrix3d level_from_current =
      attitude_rotation(current.yaw_deg, current.pitch_deg, current.roll_deg);
  // previous camera -> previous body -> level -> current body -> current camera
  return body_to_camera * level_from_current.transpose() * level_from_previous * body_to_camera.transpose();
}

Eigen::Matrix3d rotation_homography(const CameraRotationModel& camera, const Eigen::Matrix3d& rotation) {
  Eigen::Matrix3d h = camera.intrinsics * rotation * camera.intrinsics.inverse();
  if (h(2, 2) != 0.0) h /= h(2, 2);
  return h;
}

Eigen::Matrix3d attitude_homography(const CameraRotationModel& camera, const EgoPose& previous,
                                    const EgoPose& current) {
  return rotation_homography(camera, camera_rotation_between(camera.body_to_camera, previous, current));
}

Eigen::Vector2d apply_homography(const Eigen::Matrix3d& h, const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(pixel.x(), pixel.y(), 1.0);
  return {q.x() / q.z(), q.y() / q.z()};
}

std::array<double, 6> affine_from_homography(const Eigen::Matrix3d& h, int width_px, int height_px,
                                             int grid_points) {
  const int n = std::max(2, grid_points);
  // Normal equations of [x y 1] a = x' (and y'), on coordinates centred on the image for conditioning.
  const double cx = 0.5 * width_px, cy = 0.5 * height_px;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atu = Eigen::Vector3d::Zero(), atv = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d p(width_px * i / static_cast<double>(n - 1),
                              height_px * j / static_cast<double>(n - 1));
      const Eigen::Vector2d q = apply_homography(h, p);
      const Eigen::Vector3d a(p.x() - cx, p.y() - cy, 1.0);
      ata += a * a.transpose();
      atu += a * (q.x() - cx);
      atv += a * (q.y() - cy);
    }
  }
  const Eigen::Vector3d u = ata.ldlt().solve(atu);
  const Eigen::Vector3d v = ata.ldlt().solve(atv);
  // Back from centred coordinates: x' = u0 (x - cx) + u1 (y - cy) + u2 + cx.
  return {u[0], u[1], u[2] + cx - u[0] * cx - u[1] * cy, v[0], v[1], v[2] + cy - v[0] * cx - v[1] * cy};
}

bool rates_usable(const EgoPose& previous, const EgoPose& current) {
  if (!previous.rates_valid || !current.rates_valid || previous.stamp_ns <= 0 || current.stamp_ns <= 0)
    return false;
  const std::int64_t dt = current.stamp_ns - previous.stamp_ns;
  return dt > 0 && dt <= kMaxRateIntervalNs;
}

Eigen::Matrix3d camera_rotation_from_rates(const Eigen::Matrix3d& body_to_camera, const EgoPose& previous,
                                           const EgoPose& current) {
  // The mean of the two frames' body rates over the interval (trapezoid): the body turns by omega dt, so
  // directions fixed in the world turn the other way in the body frame.
  Eigen::Vector3d omega;
  for (int i = 0; i < 3; ++i)
    omega[i] = 0.5 * (previous.angular_velocity_radps[i] + current.angular_velocity_radps[i]);
  const double dt = static_cast<double>(current.stamp_ns - previous.stamp_ns) * 1e-9;
  const double angle = omega.norm() * dt;
  const Eigen::Matrix3d body = angle > 0.0 ? Eigen::AngleAxisd(-angle, omega.normalized()).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity();
  return body_to_camera * body * body_to_camera.transpose();
}

CameraMotionSelector::CameraMotionSelector(const CmcConfig& config) : config_(config) {}

Status CameraMotionSelector::set_camera(const Calibration& calibration) {
  auto model = camera_rotation_model(calibration, config_.radar_yaw_in_body_deg);
  if (!model) return model.status();
  camera_ = *model;
  has_camera_ = true;
  return Status::ok();
}

bool CameraMotionSelector::needs_attitude() const {
  return config_.mode == CmcMode::kImu || config_.mode == CmcMode::kImageThenImu;
}

void CameraMotionSelector::reset() {
  has_previous_ = false;
}

CameraMotionSelector::ImuResult CameraMotionSelector::imu_motion(const EgoPose* ego, GlobalMotion& out) {
  out = GlobalMotion{};
  if (ego == nullptr || !ego->attitude_valid || !finite_attitude(*ego)) {
    has_previous_ = false;
    return ImuResult::kUnavailable;
  }
  const EgoPose previous = previous_;
  const bool had_previous = has_previous_;
  previous_ = *ego;
  has_previous_ = true;
  if (!had_previous || !has_camera_) return ImuResult::kUnavailable;
  const bool from_rates = rates_usable(previous, *ego);
  const Eigen::Matrix3d r = from_rates ? camera_rotation_from_rates(camera_.body_to_camera, previous, *ego)
                                       : camera_rotation_between(camera_.body_to_camera, previous, *ego);
  const double cos_angle = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  if (!r.allFinite() || std::acos(cos_angle) > config_.max_rotation_deg * kDegToRad)
    return ImuResult::kRejected;
  const Eigen::Matrix3d h = rotation_homography(camera_, r);
  if (from_rates) ++counters_.imu_from_rates;
  out.affine = affine_from_homography(h, camera_.width_px, camera_.height_px);
  out.valid = std::all_of(out.affine.begin(), out.affine.end(), [](double v) { return std::isfinite(v); });
  if (!out.valid) {
    out = GlobalMotion{};
    return ImuResult::kRejected;
  }
  return ImuResult::kValid;
}

GlobalMotion CameraMotionSelector::select(const GlobalMotion& image, const EgoPose* ego) {
  ++counters_.frames;
  GlobalMotion chosen;
  switch (config_.mode) {
    case CmcMode::kOff:
      break;
    case CmcMode::kImage:
      chosen = image;
      if (image.valid) ++counters_.image_used;
      break;
    case CmcMode::kImu:
    case CmcMode::kImageThenImu: {
      GlobalMotion imu;
      const ImuResult result = imu_motion(ego, imu);
      if (config_.mode == CmcMode::kImageThenImu && image.valid) {
        chosen = image;
        ++counters_.image_used;
        break;
      }
      if (result == ImuResult::kUnavailable) ++counters_.imu_unavailable;
      if (result == ImuResult::kRejected) ++counters_.imu_rejected;
      if (result == ImuResult::kValid) {
        chosen = imu;
        ++counters_.imu_used;
        if (config_.mode == CmcMode::kImageThenImu) ++counters_.imu_fallback;
      }
      break;
    }
  }
  if (!chosen.valid) ++counters_.no_compensation;
  return chosen;
}

}  // namespace usvt::track
