// usvt::calib on sequences of the simulator (usvt::sim): ships, boats and vessels with hull-shaped radar
// returns, gt boxes of the whole silhouette, a radar clock 37 ms behind the camera and a radar mounted away
// from the camera. The two-stage estimate (PnP start, waterline refinement) must recover the extrinsic within
// 0.5 deg and 0.1 m and the offset within 5 ms; the PnP start alone does not (the reason for the refinement).

#include <unistd.h>
#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

#include <Eigen/Geometry>

#include "usvt/calib/estimate.hpp"
#include "usvt/calib/sequence_observations.hpp"
#include "usvt/calib/waterline_refinement.hpp"
#include "usvt/sim/generator.hpp"
#include "usvt/sim/scenario.hpp"

namespace usvt::calib {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct SimulatedSequence {
  std::string root;
  std::string name;
  SequenceObservations observations;
};

SimulatedSequence simulate(const std::string& preset, std::uint64_t seed, double offset_ms,
                           const std::string& mount_offset) {
  SimulatedSequence s;
  s.root = "/tmp/usvt-calib-sim-" + std::to_string(::getpid()) + "-" + preset + "-" + std::to_string(seed);
  s.name = "t-" + preset + "-" + std::to_string(seed);
  const std::string yaml = "preset: " + preset + "\nname: " + s.name + "\nseed: " + std::to_string(seed) +
                           "\nduration_s: 20\nradar: {time_offset_ms: " + std::to_string(offset_ms) +
                           ", offset_in_calibration: false, mount_offset_m: " + mount_offset + "}\n";
  auto scenario = sim::load_scenario_text(yaml, "test scenario");
  REQUIRE(scenario);
  sim::GenerateOptions options;
  options.write_images = false;
  REQUIRE(sim::generate_sequence(*scenario, s.root, options));
  auto obs = read_sequence_observations(s.root, s.name, ObservationOptions{});
  REQUIRE(obs);
  s.observations = std::move(*obs);
  REQUIRE(std::system(("rm -rf " + s.root).c_str()) == 0);
  return s;
}

TEST_CASE("calibration estimation recovers extrinsic and offset on a simulated sequence", "[calib][sim]") {
  const double offset_ms = 37.0;
  // A lake with strong sway and seven targets spread in bearing and range (docs/calibration.md lists the
  // sequences where the translation bound is not met, and why).
  const SimulatedSequence seq = simulate("lake_day_droplets", 1, offset_ms, "[0.3, -0.2, -0.4]");
  const SequenceObservations& obs = seq.observations;
  // The written calibration holds the true extrinsic (the estimate uses only its intrinsics) and offset 0.
  REQUIRE(obs.calibration.radar_time_offset_ns == 0);
  REQUIRE(obs.footprints.size() > 500);
  REQUIRE(obs.scans_without_water_plane == 0);

  EstimationConfig start_config;
  start_config.coarse_step_ns = 20 * kMs;  // a start only: stage 2 searches the offset again
  auto start = estimate(obs.radar, obs.image, obs.calibration, start_config);
  REQUIRE(start);
  const auto [start_angle_deg, start_distance_m] =
      extrinsic_difference(start->radar_to_camera, obs.calibration.radar_to_camera);

  auto refined = refine_waterline(obs.footprints, obs.boxes, obs.calibration, start->radar_to_camera,
                                  start->time_offset_ns, RefinementConfig{});
  REQUIRE(refined);
  const auto [angle_deg, distance_m] =
      extrinsic_difference(refined->radar_to_camera, obs.calibration.radar_to_camera);
  const double offset_error_ms =
      static_cast<double>(refined->time_offset_ns) / static_cast<double>(kMs) - offset_ms;
  INFO("PnP start: " << start_angle_deg << " deg, " << start_distance_m << " m, offset "
                     << start->time_offset_ns / kMs << " ms; refined: " << angle_deg << " deg, " << distance_m
                     << " m, offset error " << offset_error_ms << " ms, rms u " << refined->rms_u_px
                     << " px, v " << refined->rms_v_px << " px, " << refined->inliers << "/" << refined->boxes
                     << " boxes");
  CHECK(angle_deg < 0.5);
  CHECK(distance_m < 0.1);
  CHECK(std::abs(offset_error_ms) < 5.0);
  CHECK(refined->inliers > refined->boxes * 8 / 10);
  // The centroid-to-box-centre start is biased by the hull: the refinement is what meets the bounds.
  CHECK(start_distance_m > distance_m);
}

TEST_CASE("the water plane is fitted from comp_height and points are dropped onto it", "[calib]") {
  // Radar 2.5 m above the water, pitched 3 deg nose-down: height = up . p + 2.5.
  const Eigen::Vector3d up = Eigen::Vector3d(std::sin(3.0 * 3.14159265358979 / 180.0), 0.0,
                                             std::cos(3.0 * 3.14159265358979 / 180.0));
  std::vector<Eigen::Vector3d> points;
  std::vector<double> heights;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p(10.0 + 3.0 * i, -8.0 + 0.9 * ((7 * i) % 11), -2.0 + 0.37 * (i % 5));
    points.push_back(p);
    heights.push_back(up.dot(p) + 2.5);
  }
  auto plane = fit_water_plane(points, heights);
  REQUIRE(plane);
  CHECK(plane->up.isApprox(up, 1e-9));
  CHECK(plane->radar_height_m == Approx(2.5).margin(1e-9));
  const Eigen::Vector3d dropped = drop_to_water(*plane, points[5]);
  CHECK(up.dot(dropped) + 2.5 == Approx(0.0).margin(1e-9));
  CHECK((points[5] - dropped).cross(up).norm() == Approx(0.0).margin(1e-9));  // moved along the normal

  points.resize(3);
  heights.resize(3);
  auto too_few = fit_water_plane(points, heights);
  REQUIRE_FALSE(too_few);
  CHECK(too_few.status().code() == StatusCode::kNotFound);
}

TEST_CASE("the waterline refinement refuses a sequence without footprints", "[calib]") {
  Calibration intrinsics;
  intrinsics.camera_matrix = {1000.0, 0.0, 960.0, 0.0, 1000.0, 540.0, 0.0, 0.0, 1.0};
  std::array<double, 16> identity{};
  identity[0] = identity[5] = identity[10] = identity[15] = 1.0;
  std::vector<BoxObservation> boxes(50);
  auto r = refine_waterline({}, boxes, intrinsics, identity, 0, RefinementConfig{});
  REQUIRE_FALSE(r);
  CHECK(r.status().code() == StatusCode::kNotFound);
}

}  // namespace
}  // namespace usvt::calib
