// Geometry of the waterline refinement (usvt::calib): the water-plane fit, the footprint rectangle, and the
// refusal of a sequence without footprints. Fast; the simulated-sequence cases are in calib_sim_test.cpp.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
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

TEST_CASE("the edge-variance rectangle follows the faces of a noisy L where the smallest area need not",
          "[calib]") {
  // The two near faces of a 10 m x 4 m hull at 20 deg, 0.15 m of noise per return. The convex hull of an L is
  // a triangle: its side-aligned and hypotenuse-aligned rectangles have the same area, so noise picks one.
  const double kDeg = 3.14159265358979 / 180.0;
  const Eigen::Vector2d along(std::cos(20.0 * kDeg), std::sin(20.0 * kDeg)), across(-along.y(), along.x());
  const Eigen::Vector2d centre(40.0, -3.0);
  WaterPlane plane;
  plane.radar_height_m = 1.5;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.15);
  int area_off = 0, variance_off = 0;
  const int draws = 20;
  for (int draw = 0; draw < draws; ++draw) {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i <= 20; ++i) {
      const Eigen::Vector2d side = centre + (-5.0 + 0.5 * i) * along - 2.0 * across;
      const Eigen::Vector2d end = centre - 5.0 * along + (-2.0 + 0.2 * i) * across;
      for (const auto& q : {side, end})
        points.emplace_back(q.x() + noise(rng), q.y() + noise(rng), -1.5);
    }
    // Angle between the rectangle's axes and the hull's, folded to [0, 45] deg.
    const auto axis_error_deg = [&](const FootprintRectangle& rect) {
      const double a = std::atan2(rect.axes[0].y(), rect.axes[0].x()) / kDeg - 20.0;
      const double folded = std::fmod(std::fmod(a, 90.0) + 90.0, 90.0);
      return std::min(folded, 90.0 - folded);
    };
    if (axis_error_deg(fit_footprint_rectangle(plane, points, true, 1.0)) > 5.0) ++area_off;
    const FootprintRectangle rect =
        fit_footprint_rectangle(plane, points, true, 1.0, RectangleCriterion::kEdgeVariance);
    if (axis_error_deg(rect) > 2.0) ++variance_off;
    // The near face (the box bottom) where it is, up to the axis error at the corner.
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& c : rect.corners())
      nearest = std::min(nearest, (Eigen::Vector2d(c.x(), c.y()) - centre).dot(across));
    CHECK(nearest == Approx(-2.0).margin(0.2));  // 2 deg over the 5 m half-length: 0.17 m
  }
  INFO("rectangles more than 5 deg off the faces: smallest area " << area_off << " of " << draws);
  CHECK(area_off > 0);
  CHECK(variance_off == 0);
}

// A 10 m x 4 m hull moving at (2, -1) m/s across a level water plane, seen by a radar that rolls, pitches and
// heaves from scan to scan (15 Hz): the returns of its near side and both ends in each scan's radar frame.
struct SwayingScene {
  static constexpr double kPeriodS = 1.0 / 15.0;
  std::vector<Eigen::Quaterniond> level_to_radar;
  std::vector<double> radar_height_m;
  Eigen::Vector2d velocity{2.0, -1.0};

  explicit SwayingScene(int scans) {
    for (int j = 0; j < scans; ++j) {
      const double roll = 0.05 * std::sin(1.3 * j), pitch = 0.03 * std::cos(0.9 * j);
      const Eigen::Vector3d up(std::sin(pitch), -std::sin(roll) * std::cos(pitch),
                               std::cos(roll) * std::cos(pitch));
      level_to_radar.push_back(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up.normalized()));
      radar_height_m.push_back(1.5 + 0.2 * std::sin(0.7 * j));
    }
  }
  double time_s(int j) const { return j * kPeriodS; }
  WaterPlane plane(int j) const {
    WaterPlane p;
    p.up = level_to_radar[j] * Eigen::Vector3d::UnitZ();
    p.radar_height_m = radar_height_m[j];
    return p;
  }
  // Levelled hull points at scan j's time.
  std::vector<Eigen::Vector2d> hull(int j) const {
    const Eigen::Vector2d centre = Eigen::Vector2d(30.0, 6.0) + velocity * time_s(j);
    std::vector<Eigen::Vector2d> out;
    for (int i = 0; i <= 10; ++i) {
      out.push_back(centre + Eigen::Vector2d(-5.0 + i, -2.0));
      out.push_back(centre + Eigen::Vector2d(-5.0, -2.0 + 0.4 * i));
      out.push_back(centre + Eigen::Vector2d(5.0, -2.0 + 0.4 * i));
    }
    return out;
  }
  Eigen::Vector3d to_radar(int j, const Eigen::Vector2d& q) const {
    return level_to_radar[j] * Eigen::Vector3d(q.x(), q.y(), -radar_height_m[j]);
  }
};

TEST_CASE(
    "a footprint accumulated over neighbouring scans lies on the scan's own hull through sway and motion",
    "[calib]") {
  const SwayingScene scene(9);
  std::vector<ScanFootprint> scans;
  for (int j = 0; j < 9; ++j) {
    ScanFootprint f;
    f.stamp_ns = static_cast<std::int64_t>(std::llround(scene.time_s(j) * 1e9));
    f.plane = scene.plane(j);
    for (const auto& q : scene.hull(j))
      f.points_m.push_back(scene.to_radar(j, q));
    scans.push_back(std::move(f));
  }
  const std::size_t k = 4;
  // +-150 ms at 15 Hz: scans 2..6.
  const auto points = accumulate_footprint(scans, k, 150'000'000);
  REQUIRE(points.size() == 5 * scans[k].points_m.size());
  const Eigen::Quaterniond radar_to_level = scene.level_to_radar[k].conjugate();
  const Eigen::Vector2d centre = Eigen::Vector2d(30.0, 6.0) + scene.velocity * scene.time_s(k);
  for (const auto& p : points) {
    const Eigen::Vector3d q = radar_to_level * p;
    CHECK(q.z() == Approx(-scene.radar_height_m[k]).margin(1e-9));  // on scan k's water plane
    // On one of the faces of the hull where it is at scan k's time.
    const Eigen::Vector2d d = q.head<2>() - centre;
    const double off_face = std::min(std::abs(d.y() + 2.0), std::abs(std::abs(d.x()) - 5.0));
    CHECK(off_face == Approx(0.0).margin(1e-6));
    CHECK(d.x() >= -5.0 - 1e-6);
    CHECK(d.x() <= 5.0 + 1e-6);
  }
  // No window, or a window shorter than a scan period: the scan's own points.
  CHECK(accumulate_footprint(scans, k, 0) == scans[k].points_m);
  CHECK(accumulate_footprint(scans, k, 50'000'000) == scans[k].points_m);
  // At the first scan the window holds the scans after it only.
  CHECK(accumulate_footprint(scans, 0, 150'000'000).size() == 3 * scans[0].points_m.size());
  CHECK(accumulate_footprint(scans, scans.size(), 150'000'000).empty());
}

TEST_CASE("a rectangle fitted to a multi-scan footprint places the near face closer than one scan's",
          "[calib]") {
  // Range-like noise of 0.15 m on every return; the near face (y = -2 in the hull frame) is what the box
  // bottom sees. Median error of its fitted position over the scans, one scan against +-200 ms.
  const SwayingScene scene(31);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.15);
  std::vector<ScanFootprint> scans;
  for (int j = 0; j < 31; ++j) {
    ScanFootprint f;
    f.stamp_ns = static_cast<std::int64_t>(std::llround(scene.time_s(j) * 1e9));
    f.plane = scene.plane(j);
    for (auto q : scene.hull(j)) {
      q += Eigen::Vector2d(noise(rng), noise(rng));
      f.points_m.push_back(scene.to_radar(j, q));
    }
    scans.push_back(std::move(f));
  }
  const auto near_face_error = [&](std::size_t k, const std::vector<Eigen::Vector3d>& points) {
    const FootprintRectangle rect = fit_footprint_rectangle(scans[k].plane, points, true, 1.0);
    const Eigen::Quaterniond radar_to_level = scene.level_to_radar[k].conjugate();
    const Eigen::Vector2d centre = Eigen::Vector2d(30.0, 6.0) + scene.velocity * scene.time_s(k);
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& c : rect.corners())
      lowest = std::min(lowest, (radar_to_level * c).y() - centre.y());
    return std::abs(lowest + 2.0);
  };
  std::vector<double> single, window;
  for (std::size_t k = 3; k + 3 < scans.size(); ++k) {
    single.push_back(near_face_error(k, scans[k].points_m));
    window.push_back(near_face_error(k, accumulate_footprint(scans, k, 200'000'000)));
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  INFO("median near-face error: one scan " << median(single) << " m, +-200 ms " << median(window) << " m");
  CHECK(median(window) < 0.6 * median(single));
  CHECK(median(window) < 0.07);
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
