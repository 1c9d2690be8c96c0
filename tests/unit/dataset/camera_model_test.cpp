#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>

#include "usvt/geometry/camera_model.hpp"

using usvt::Calibration;
using usvt::RadarPoint;
using usvt::geometry::CameraModel;

namespace {

// Radar x forward, y left, z up -> camera x right, y down, z forward.
Calibration axis_swap_calibration(bool distorted) {
  Calibration c;
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  c.camera_matrix = {1000, 0, 960, 0, 1000, 540, 0, 0, 1};
  c.radar_to_camera = {0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1};
  if (distorted) c.distortion = {-0.2, 0.05, 0.001, -0.002, 0.01};
  return c;
}

}  // namespace

TEST_CASE("projection matches hand-computed values", "[geometry][camera]") {
  SECTION("pinhole") {
    auto model = CameraModel::from_calibration(axis_swap_calibration(false));
    REQUIRE(model.has_value());
    // Radar (10, -1, 0.5) is camera (1, -0.5, 10): x = 0.1, y = -0.05.
    const auto p = model->project_radar_point({10.0, -1.0, 0.5});
    CHECK(p.depth_m == Approx(10.0));
    CHECK(p.u_px == Approx(1060.0).margin(1e-9));
    CHECK(p.v_px == Approx(490.0).margin(1e-9));
    CHECK(p.in_image());
  }
  SECTION("with k1, k2, p1, p2, k3") {
    auto model = CameraModel::from_calibration(axis_swap_calibration(true));
    REQUIRE(model.has_value());
    // r2 = 0.0125, radial = 0.99750783203125,
    // x' = 0.1 radial + 2 p1 x y + p2 (r2 + 2 x^2) = 0.099675783203125
    // y' = -0.05 radial + p1 (r2 + 2 y^2) + 2 p2 x y = -0.0498378916015625
    const auto p = model->project_radar_point({10.0, -1.0, 0.5});
    CHECK(p.u_px == Approx(1059.675783203125).margin(1e-9));
    CHECK(p.v_px == Approx(490.1621083984375).margin(1e-9));
  }
}

TEST_CASE("behind-camera and outside-image points are flagged", "[geometry][camera]") {
  for (const bool distorted : {false, true}) {
    auto model = CameraModel::from_calibration(axis_swap_calibration(distorted));
    REQUIRE(model.has_value());
    const auto behind = model->project_radar_point({-5.0, 0.0, 0.0});
    CHECK(behind.behind_camera);
    CHECK_FALSE(behind.in_image());
    const auto at_zero = model->project_radar_point({0.0, 1.0, 0.0});
    CHECK(at_zero.behind_camera);
    const auto wide = model->project_radar_point({10.0, -20.0, 0.0});  // x = 2: far right
    CHECK_FALSE(wide.behind_camera);
    CHECK(wide.outside_image);
    // 80 degrees off axis: the distortion polynomial would fold this back into the image.
    const auto folded = model->project_radar_point({1.0, 5.67, 0.0});
    CHECK(folded.outside_image);
  }

  auto model = CameraModel::from_calibration(axis_swap_calibration(false));
  REQUIRE(model.has_value());
  std::vector<RadarPoint> points(3);
  points[0].x_m = 10.0F;  // straight ahead
  points[1].x_m = -3.0F;  // behind
  points[2].x_m = 10.0F;
  points[2].y_m = -20.0F;  // off to the right
  points[1].flags = usvt::kPointHasLabel | usvt::kPointHasUv;
  model->project_points(points);
  CHECK(points[0].flags == usvt::kPointHasUv);
  CHECK(points[0].u_px == Approx(960.0F));
  CHECK(points[1].flags == (usvt::kPointHasLabel | usvt::kPointBehindCamera));
  CHECK(points[2].flags == (usvt::kPointHasUv | usvt::kPointOutsideImage));
}

TEST_CASE("undistort inverts distort inside the image", "[geometry][camera]") {
  auto model = CameraModel::from_calibration(axis_swap_calibration(true));
  REQUIRE(model.has_value());
  for (const Eigen::Vector2d& xy :
       {Eigen::Vector2d(0.1, -0.05), Eigen::Vector2d(-0.7, 0.4), Eigen::Vector2d(0, 0)}) {
    const Eigen::Vector2d uv = model->distort_normalized(xy);
    const Eigen::Vector2d back = model->undistort_pixel(uv);
    CHECK(back.x() == Approx(xy.x()).margin(1e-7));
    CHECK(back.y() == Approx(xy.y()).margin(1e-7));
  }
  const Eigen::Vector2d pinhole = model->undistort_to_pixel(model->distort_normalized({0.1, -0.05}));
  CHECK(pinhole.x() == Approx(1060.0).margin(1e-4));
  CHECK(pinhole.y() == Approx(490.0).margin(1e-4));
}

TEST_CASE("projection agrees with cv::projectPoints", "[geometry][camera]") {
  Calibration c = axis_swap_calibration(true);
  c.camera_matrix = {1210.5, 0.0, 955.0, 0.0, 1198.25, 547.5, 0.0, 0.0, 1.0};
  c.radar_to_camera[3] = 0.12;
  c.radar_to_camera[7] = 0.8;
  c.radar_to_camera[11] = -0.3;
  auto model = CameraModel::from_calibration(c);
  REQUIRE(model.has_value());

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> forward(5.0, 200.0);
  std::uniform_real_distribution<double> lateral(-0.8, 0.8);
  std::vector<cv::Point3d> camera_points;
  std::vector<Eigen::Vector3d> radar_points;
  for (int i = 0; i < 200; ++i) {
    const double x = forward(rng);
    const Eigen::Vector3d radar(x, x * lateral(rng), x * 0.5 * lateral(rng));
    radar_points.push_back(radar);
    const Eigen::Vector3d cam = model->radar_to_camera(radar);
    camera_points.emplace_back(cam.x(), cam.y(), cam.z());
  }
  const cv::Mat k(3, 3, CV_64F, c.camera_matrix.data());
  const cv::Mat dist(1, 5, CV_64F, c.distortion.data());
  std::vector<cv::Point2d> expected;
  cv::projectPoints(camera_points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, dist, expected);
  for (std::size_t i = 0; i < radar_points.size(); ++i) {
    const auto p = model->project_radar_point(radar_points[i]);
    CHECK(p.u_px == Approx(expected[i].x).margin(1e-6));
    CHECK(p.v_px == Approx(expected[i].y).margin(1e-6));
  }
}

TEST_CASE("invalid calibrations are rejected", "[geometry][camera]") {
  Calibration c = axis_swap_calibration(false);
  c.camera_matrix[0] = 0.0;
  CHECK(CameraModel::from_calibration(c).status().code() == usvt::StatusCode::kInvalidArgument);
  c = axis_swap_calibration(false);
  c.radar_to_camera[15] = 0.0;
  CHECK_FALSE(CameraModel::from_calibration(c).has_value());
  c = axis_swap_calibration(false);
  c.camera_matrix[8] = 2.0;
  CHECK_FALSE(CameraModel::from_calibration(c).has_value());
}
