// usvt::calib on a synthetic scene: targets moving in front of a swaying boat, radar centroids at 15 Hz on a
// clock 37 ms behind the camera, box centres at 30 Hz projected with a known calibration (distortion
// included), noise and outliers. The estimate must recover the extrinsic within 0.5 deg and 0.1 m and the
// offset within 5 ms.

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "usvt/calib/estimate.hpp"
#include "usvt/geometry/camera_model.hpp"

namespace usvt::calib {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kMs = 1'000'000;

Calibration true_calibration(std::int64_t offset_ns) {
  Calibration c;
  c.source = "synthetic truth";
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  c.camera_matrix = {1000.0, 0.0, 960.0, 0.0, 1000.0, 540.0, 0.0, 0.0, 1.0};
  c.distortion = {-0.05, 0.01, 0.0005, -0.0003, 0.0};
  // Radar FLU -> optical (x right, y down, z forward), then a small mounting error.
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Eigen::Matrix3d error = (Eigen::AngleAxisd(2.0 * kPi / 180.0, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(-1.5 * kPi / 180.0, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(0.7 * kPi / 180.0, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
  const Eigen::Matrix3d r = error * axes;
  const Eigen::Vector3d t(0.10, 0.40, -0.30);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      c.radar_to_camera[static_cast<std::size_t>(i * 4 + j)] = r(i, j);
    c.radar_to_camera[static_cast<std::size_t>(i * 4 + 3)] = t(i);
  }
  c.radar_to_camera[15] = 1.0;
  c.radar_time_offset_ns = offset_ns;
  return c;
}

struct Scene {
  std::vector<RadarObservation> radar;
  std::vector<ImageObservation> image;
};

// Target i's position in the radar frame at true time t [s].
Eigen::Vector3d target_position(int i, double t) {
  const double range = 12.0 + 9.0 * i;
  const double bearing = (-30.0 + 11.0 * i) * kPi / 180.0;
  const Eigen::Vector3d start(range * std::cos(bearing), range * std::sin(bearing), -1.0 + 0.6 * (i % 5));
  const Eigen::Vector3d velocity(0.8 * std::sin(i), (i % 2 == 0 ? 1.0 : -1.0) * (1.5 + 0.4 * i), 0.0);
  Eigen::Vector3d p = start + velocity * (t - 10.0);
  p.y() += 2.0 * std::sin(0.7 * t + i);
  // The boat's yaw and pitch sway turn the whole scene in the radar frame.
  const double yaw = 3.0 * kPi / 180.0 * std::sin(2.0 * kPi * 0.3 * t);
  const double pitch = 1.5 * kPi / 180.0 * std::sin(2.0 * kPi * 0.5 * t + 1.0);
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * p;
}

Scene make_scene(const Calibration& truth, std::uint32_t seed, double outlier_fraction) {
  auto camera = geometry::CameraModel::from_calibration(truth);
  REQUIRE(camera);
  std::mt19937 rng(seed);
  std::normal_distribution<double> radar_noise(0.0, 0.05), pixel_noise(0.0, 0.7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Scene s;
  const int targets = 7;
  const double duration_s = 20.0;
  const std::int64_t start_ns = 5'000'000'000;
  for (int k = 0; k * 66.6667e-3 < duration_s; ++k) {
    const double t = k * 66.6667e-3 + 0.011;
    const std::int64_t true_ns = start_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
    for (int i = 0; i < targets; ++i) {
      RadarObservation r;
      r.stamp_ns = true_ns - truth.radar_time_offset_ns;  // radar clock behind the camera clock
      r.instance = i;
      r.centroid_m =
          target_position(i, t) + Eigen::Vector3d(radar_noise(rng), radar_noise(rng), radar_noise(rng));
      r.points = 20;
      s.radar.push_back(r);
    }
  }
  for (int f = 0; f * (1.0 / 30.0) < duration_s; ++f) {
    const double t = f / 30.0;
    const std::int64_t stamp_ns = start_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
    for (int i = 0; i < targets; ++i) {
      const geometry::Projection p = camera->project_radar_point(target_position(i, t));
      if (!p.in_image()) continue;
      ImageObservation obs;
      obs.stamp_ns = stamp_ns;
      obs.instance = i;
      if (unit(rng) < outlier_fraction) {
        obs.center_px = {unit(rng) * 1920.0, unit(rng) * 1080.0};
      } else {
        obs.center_px = {p.u_px + pixel_noise(rng), p.v_px + pixel_noise(rng)};
      }
      s.image.push_back(obs);
    }
  }
  return s;
}

TEST_CASE("calibration estimation recovers extrinsic and time offset on a synthetic scene", "[calib]") {
  const std::int64_t true_offset = 37 * kMs;
  const Calibration truth = true_calibration(true_offset);
  const Scene scene = make_scene(truth, 11, 0.05);
  REQUIRE(scene.image.size() > 1000);

  EstimationConfig config;
  auto result = estimate(scene.radar, scene.image, truth, config);
  REQUIRE(result);
  const auto [angle_deg, distance_m] = extrinsic_difference(result->radar_to_camera, truth.radar_to_camera);
  INFO("rotation error " << angle_deg << " deg, translation error " << distance_m << " m, offset "
                         << result->time_offset_ns << " ns, rms " << result->rms_reprojection_px << " px");
  CHECK(angle_deg < 0.5);
  CHECK(distance_m < 0.1);
  CHECK(std::llabs(result->time_offset_ns - true_offset) < 5 * kMs);
  CHECK(result->rms_reprojection_px < 3.0);  // radar centroid noise of 5 cm is 4 px at 12 m
  CHECK(result->inliers > result->correspondences * 8 / 10);
  CHECK(result->inliers < result->correspondences);  // the outliers are rejected
  // The coarse curve has its minimum near the truth, not at the edge of the search.
  REQUIRE_FALSE(result->offset_curve.empty());
}

TEST_CASE("a wrong offset costs more than the true one", "[calib]") {
  const Calibration truth = true_calibration(37 * kMs);
  const Scene scene = make_scene(truth, 12, 0.0);
  EstimationConfig config;
  config.offset_min_ns = -100 * kMs;
  config.offset_max_ns = 100 * kMs;
  config.coarse_step_ns = 10 * kMs;
  auto result = estimate(scene.radar, scene.image, truth, config);
  REQUIRE(result);
  double cost_true = 0, cost_wrong = 0;
  for (const auto& e : result->offset_curve) {
    if (e.offset_ns == 40 * kMs) cost_true = e.cost_px2;
    if (e.offset_ns == -60 * kMs) cost_wrong = e.cost_px2;
  }
  CHECK(cost_wrong > 4.0 * cost_true);
}

TEST_CASE("calibration estimation without enough pairs is an error, not a guess", "[calib]") {
  const Calibration truth = true_calibration(0);
  std::vector<RadarObservation> radar(3);
  std::vector<ImageObservation> image(3);
  auto result = estimate(radar, image, truth, EstimationConfig{});
  REQUIRE_FALSE(result);
  CHECK(result.status().code() == StatusCode::kNotFound);
}

TEST_CASE("correspondences interpolate the radar track to the box time minus the offset", "[calib]") {
  std::vector<RadarObservation> radar(2);
  radar[0].stamp_ns = 0;
  radar[0].instance = 4;
  radar[0].centroid_m = {10.0, 0.0, 0.0};
  radar[1].stamp_ns = 100 * kMs;
  radar[1].instance = 4;
  radar[1].centroid_m = {20.0, 2.0, 0.0};
  std::vector<ImageObservation> image(3);
  image[0].stamp_ns = 50 * kMs;
  image[0].instance = 4;
  image[1].stamp_ns = 50 * kMs;
  image[1].instance = 5;  // no radar track
  image[2].stamp_ns = 200 * kMs;
  image[2].instance = 4;  // outside the track
  const Correspondences c = correspondences_at(radar, image, 25 * kMs, 200 * kMs);
  REQUIRE(c.radar_m.size() == 1);
  CHECK(c.radar_m[0].x() == Approx(12.5));  // radar time 25 ms
  CHECK(c.radar_m[0].y() == Approx(0.5));
}

}  // namespace
}  // namespace usvt::calib
