#include "usvt/geometry/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace usvt::geometry {

Expected<CameraModel> CameraModel::from_calibration(const Calibration& calib) {
  const auto& k = calib.camera_matrix;
  const std::string where = calib.source.empty() ? std::string("calibration") : calib.source;
  if (!(k[0] > 0.0) || !(k[4] > 0.0)) {
    return error(StatusCode::kInvalidArgument, where + ": camera_matrix fx and fy must be > 0");
  }
  if (k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 || k[3] != 0.0) {
    return error(StatusCode::kInvalidArgument, where + ": camera_matrix must be [fx s cx; 0 fy cy; 0 0 1]");
  }
  const auto& t = calib.radar_to_camera;
  if (t[12] != 0.0 || t[13] != 0.0 || t[14] != 0.0 || t[15] != 1.0) {
    return error(StatusCode::kInvalidArgument, where + ": radar_to_camera last row must be 0 0 0 1");
  }
  for (const double v : calib.distortion) {
    if (!std::isfinite(v)) return error(StatusCode::kInvalidArgument, where + ": distortion is not finite");
  }
  return CameraModel(calib);
}

CameraModel::CameraModel(const Calibration& calib) : calib_(calib) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      k_(r, c) = calib.camera_matrix[static_cast<std::size_t>(r * 3 + c)];
  }
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c)
      t_(r, c) = calib.radar_to_camera[static_cast<std::size_t>(r * 4 + c)];
  }
  has_distortion_ =
      std::any_of(calib.distortion.begin(), calib.distortion.end(), [](double d) { return d != 0.0; });
  if (has_distortion_ && calib.image_width_px > 0 && calib.image_height_px > 0) {
    const double w = static_cast<double>(calib.image_width_px);
    const double h = static_cast<double>(calib.image_height_px);
    double max_r2 = 0.0;
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(w, 0.0),
                                          Eigen::Vector2d(0.0, h), Eigen::Vector2d(w, h)}) {
      max_r2 = std::max(max_r2, undistort_pixel(corner).squaredNorm());
    }
    max_radius2_ = max_r2 * kFoldMargin * kFoldMargin;
  }
}

Eigen::Vector3d CameraModel::radar_to_camera(const Eigen::Vector3d& radar_point_m) const {
  return t_.topLeftCorner<3, 3>() * radar_point_m + t_.topRightCorner<3, 1>();
}

Eigen::Vector2d CameraModel::distort_normalized(const Eigen::Vector2d& xy) const {
  const auto& d = calib_.distortion;
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = xy.x();
  const double y = xy.y();
  double xd = x;
  double yd = y;
  if (has_distortion_) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  }
  return {k_(0, 0) * xd + k_(0, 1) * yd + k_(0, 2), k_(1, 1) * yd + k_(1, 2)};
}

Eigen::Vector2d CameraModel::undistort_pixel(const Eigen::Vector2d& uv_px) const {
  // Distorted normalised coordinates.
  const double yd = (uv_px.y() - k_(1, 2)) / k_(1, 1);
  const double xd = (uv_px.x() - k_(0, 2) - k_(0, 1) * yd) / k_(0, 0);
  if (!has_distortion_) return {xd, yd};
  const auto& d = calib_.distortion;
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  double x = xd;
  double y = yd;
  constexpr int kIterations = 20;
  for (int i = 0; i < kIterations; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    if (!(std::fabs(radial) > 1e-12)) break;
    const double dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

Eigen::Vector2d CameraModel::undistort_to_pixel(const Eigen::Vector2d& uv_px) const {
  const Eigen::Vector2d xy = undistort_pixel(uv_px);
  return {k_(0, 0) * xy.x() + k_(0, 1) * xy.y() + k_(0, 2), k_(1, 1) * xy.y() + k_(1, 2)};
}

Projection CameraModel::project_camera_point(const Eigen::Vector3d& camera_point_m) const {
  Projection p;
  p.depth_m = camera_point_m.z();
  if (!(p.depth_m > kMinDepthM)) {
    p.behind_camera = true;
    return p;
  }
  const Eigen::Vector2d xy(camera_point_m.x() / p.depth_m, camera_point_m.y() / p.depth_m);
  const bool beyond_fold = max_radius2_ > 0.0 && xy.squaredNorm() > max_radius2_;
  // Beyond the fold the polynomial is meaningless: use the pinhole position (surely off-image).
  const Eigen::Vector2d uv = beyond_fold ? Eigen::Vector2d(k_(0, 0) * xy.x() + k_(0, 1) * xy.y() + k_(0, 2),
                                                           k_(1, 1) * xy.y() + k_(1, 2))
                                         : distort_normalized(xy);
  p.u_px = uv.x();
  p.v_px = uv.y();
  if (calib_.image_width_px > 0 && calib_.image_height_px > 0) {
    p.outside_image = beyond_fold || !(p.u_px >= 0.0 && p.u_px < static_cast<double>(calib_.image_width_px) &&
                                       p.v_px >= 0.0 && p.v_px < static_cast<double>(calib_.image_height_px));
  }
  return p;
}

Projection CameraModel::project_radar_point(const Eigen::Vector3d& radar_point_m) const {
  return project_camera_point(radar_to_camera(radar_point_m));
}

void CameraModel::project_points(std::vector<RadarPoint>& points) const {
  constexpr auto kCleared =
      static_cast<std::uint16_t>(~(kPointHasUv | kPointBehindCamera | kPointOutsideImage) & 0xFFFFU);
  for (auto& point : points) {
    const Projection p = project_radar_point(Eigen::Vector3d(point.x_m, point.y_m, point.z_m));
    point.flags = static_cast<std::uint16_t>(point.flags & kCleared);
    if (p.behind_camera) {
      point.u_px = 0.0F;
      point.v_px = 0.0F;
      point.flags = static_cast<std::uint16_t>(point.flags | kPointBehindCamera);
      continue;
    }
    point.u_px = static_cast<float>(p.u_px);
    point.v_px = static_cast<float>(p.v_px);
    point.flags = static_cast<std::uint16_t>(point.flags | kPointHasUv);
    if (p.outside_image) point.flags = static_cast<std::uint16_t>(point.flags | kPointOutsideImage);
  }
}

}  // namespace usvt::geometry
