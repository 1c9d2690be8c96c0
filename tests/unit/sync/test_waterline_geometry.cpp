// Geometry of the waterline refinement (usvt::calib): the water-plane fit, the footprint rectangle, and the
// refusal of a sequence without footprints. Fast; the simulated-sequence cases are in test_calib_sim.cpp.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "usvt/calib/target_jackknife.hpp"
#include "usvt/calib/waterline_refinement.hpp"

namespace usvt::calib {
namespace {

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

  // Returns on one line (a single straight bank) leave the plane undetermined.
  std::vector<Eigen::Vector3d> line;
  std::vector<double> line_heights;
  for (int i = 0; i < 20; ++i) {
    line.emplace_back(10.0 + 2.0 * i, 1.0 + 0.5 * i, -1.0 + 0.1 * i);
    line_heights.push_back(up.dot(line.back()) + 2.5);
  }
  auto collinear = fit_water_plane(line, line_heights);
  REQUIRE_FALSE(collinear);
  CHECK(collinear.status().code() == StatusCode::kNotFound);
  CHECK_THAT(collinear.status().message(), Catch::Contains("collinear"));
  // Returns all at one height (a flat scene) cannot tell the tilt from the radar's height either.
  std::vector<Eigen::Vector3d> flat = points;
  for (auto& p : flat)
    p.z() = -2.0;
  std::vector<double> flat_heights;
  for (const auto& p : flat)
    flat_heights.push_back(up.dot(p) + 2.5);
  auto coplanar = fit_water_plane(flat, flat_heights);
  REQUIRE_FALSE(coplanar);
  CHECK(coplanar.status().code() == StatusCode::kNotFound);

  points.resize(3);
  heights.resize(3);
  auto too_few = fit_water_plane(points, heights);
  REQUIRE_FALSE(too_few);
  CHECK(too_few.status().code() == StatusCode::kNotFound);
}

TEST_CASE("the footprint rectangle is the hull outline of an L of returns and shrinks about its centre",
          "[calib]") {
  // A 10 m x 4 m outline at 30 deg, centred at (20, 5) on a level water plane 1.5 m below the radar; returns
  // on the two faces turned towards the radar only.
  const double kDeg = 3.14159265358979 / 180.0;
  const Eigen::Vector2d along(std::cos(30.0 * kDeg), std::sin(30.0 * kDeg)), across(-along.y(), along.x());
  const Eigen::Vector2d centre(20.0, 5.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i <= 10; ++i) {
    const Eigen::Vector2d side = centre + (-5.0 + i) * along - 2.0 * across;
    const Eigen::Vector2d end = centre - 5.0 * along + (-2.0 + 0.4 * i) * across;
    points.emplace_back(side.x(), side.y(), -1.5);
    points.emplace_back(end.x(), end.y(), -1.5);
  }
  WaterPlane plane;
  plane.radar_height_m = 1.5;
  const FootprintRectangle rect = fit_footprint_rectangle(plane, points);
  CHECK(rect.centre.isApprox(Eigen::Vector3d(20.0, 5.0, -1.5), 1e-6));
  const double long_side = std::max(rect.half_extent_m[0], rect.half_extent_m[1]);
  const double short_side = std::min(rect.half_extent_m[0], rect.half_extent_m[1]);
  CHECK(long_side == Approx(5.0).margin(1e-6));
  CHECK(short_side == Approx(2.0).margin(1e-6));
  for (const auto& c : rect.corners(0.9)) {
    const Eigen::Vector2d d = Eigen::Vector2d(c.x(), c.y()) - centre;
    CHECK(std::abs(d.dot(along)) == Approx(4.5).margin(1e-6));
    CHECK(std::abs(d.dot(across)) == Approx(1.8).margin(1e-6));
    CHECK(c.z() == Approx(-1.5).margin(1e-9));
  }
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

TEST_CASE("the jackknife over targets refuses a sequence with fewer than three targets", "[calib]") {
  Calibration intrinsics;
  intrinsics.camera_matrix = {1000.0, 0.0, 960.0, 0.0, 1000.0, 540.0, 0.0, 0.0, 1.0};
  std::vector<RadarFootprint> footprints(4);
  std::vector<BoxObservation> boxes(60);
  for (std::size_t i = 0; i < footprints.size(); ++i)
    footprints[i].instance = static_cast<int>(i % 2) + 1;
  for (std::size_t i = 0; i < boxes.size(); ++i)
    boxes[i].instance = static_cast<int>(i % 3) + 1;
  // Instance 3 has boxes but no radar: two targets count.
  CHECK(count_targets(footprints, boxes) == 2);
  Refinement full;
  full.radar_to_camera[0] = full.radar_to_camera[5] = full.radar_to_camera[10] = full.radar_to_camera[15] =
      1.0;
  auto j = jackknife_by_target(footprints, boxes, intrinsics, full, RefinementConfig{});
  REQUIRE_FALSE(j);
  CHECK(j.status().code() == StatusCode::kNotFound);
  CHECK_THAT(j.status().message(), Catch::Contains("2 target(s)"));
}

}  // namespace
}  // namespace usvt::calib
