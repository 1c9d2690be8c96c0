// World-frame state of fusion tracks (docs/fusion.md, "World-frame state"): the constant-velocity filter on a
// track's cluster centroids, its outlier gate, ENU from the ego pose, latitude / longitude from its anchor.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "usvt/geometry/geodesy.hpp"
#include "usvt/track/world_state.hpp"

using namespace usvt::track;

namespace {

constexpr double kRate = 10.0;  // filter steps per second in these tests
constexpr double kPi = 3.14159265358979323846;

// An ego at (east, north) heading `yaw_deg` (clockwise from north), its ENU anchored at a point in a river.
usvt::EgoPose ego_at(double east, double north, double yaw_deg) {
  usvt::EgoPose e;
  e.east_m = east;
  e.north_m = north;
  e.yaw_deg = yaw_deg;
  e.position_valid = e.attitude_valid = true;
  e.origin_valid = true;
  e.origin_latitude_deg = 30.5;
  e.origin_longitude_deg = 114.3;
  e.origin_altitude_m = 20.0;
  return e;
}

// The radar-frame position (x forward, y left) of an ENU point seen from `ego`.
std::array<double, 2> radar_of(const usvt::EgoPose& ego, double east, double north) {
  const double de = east - ego.east_m, dn = north - ego.north_m;
  const double h = ego.yaw_deg * kPi / 180.0;  // forward = (sin h, cos h), left = (-cos h, sin h)
  return {de * std::sin(h) + dn * std::cos(h), -de * std::cos(h) + dn * std::sin(h)};
}

}  // namespace

TEST_CASE("ENU geodesy round-trips to well below a millimetre", "[track][world][geometry]") {
  const usvt::geometry::LocalEnuFrame frame(30.5, 114.3, 20.0);
  for (const Eigen::Vector3d& enu : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1500.0, -820.0, 3.0),
                                     Eigen::Vector3d(-4000.0, 6000.0, -15.0)}) {
    const usvt::geometry::Geodetic g = frame.to_geodetic(enu);
    CHECK((frame.to_enu(g.latitude_deg, g.longitude_deg, g.altitude_m) - enu).norm() < 1e-4);
  }
  CHECK(frame.to_geodetic({0, 0, 0}).latitude_deg == Approx(30.5).epsilon(1e-12));
}

TEST_CASE("A boat at constant velocity: speed, course and position over ground from a turning, moving ego",
          "[track][world]") {
  FusionConfig config;
  WorldFilter filter;
  // The boat: from (200, 100) east/north at 3 m/s heading 60 deg; the ego: 2 m/s north, turning 3 deg/s.
  const double course = 60.0 * kPi / 180.0;
  const double ve = 3.0 * std::sin(course), vn = 3.0 * std::cos(course);
  usvt::TrackWorld out;
  for (std::uint32_t step = 1; step <= 100; ++step) {
    const double t = (step - 1) / kRate;
    const usvt::EgoPose ego = ego_at(0.0, 2.0 * t, 3.0 * t);
    const FrameGeometry geo = frame_geometry(ego, 0.0);
    REQUIRE(geo.frame == StateFrame::kEnu);
    const double east = 200.0 + ve * t, north = 100.0 + vn * t;
    const auto radar = radar_of(ego, east, north);
    // Centroid noise: a deterministic +-1 m wobble along the hull.
    const double wobble = (step % 3 == 0 ? 1.0 : -0.5);
    const auto xy = to_state_frame(geo, radar[0] + wobble, radar[1]);
    CHECK(world_filter_observe(filter, xy, std::hypot(radar[0], radar[1]), step, kRate, geo.frame, config));
    world_filter_fill(filter, step, kRate, geo, config, out);
    if (step == 100) {
      REQUIRE(out.valid);
      CHECK(out.east_m == Approx(east).margin(1.5));
      CHECK(out.north_m == Approx(north).margin(1.5));
      CHECK(out.speed_mps == Approx(3.0).margin(0.3));
      CHECK(out.course_deg == Approx(60.0).margin(6.0));
      // The stated 1-sigma: the filter's own part (below 3 m here) and the hull-face bias at this range.
      const double bias =
          std::max(config.centroid_bias_m, config.centroid_bias_frac * std::hypot(radar[0], radar[1]));
      CHECK(out.position_std_m > bias);
      CHECK(out.position_std_m < std::hypot(3.0, bias));
      CHECK(out.course_std_deg < 10.0);
      REQUIRE(out.geodetic_valid);
      const usvt::geometry::LocalEnuFrame enu(30.5, 114.3, 20.0);
      const Eigen::Vector3d back = enu.to_enu(out.latitude_deg, out.longitude_deg, 20.0);
      CHECK(back.x() == Approx(out.east_m).margin(1e-3));
      CHECK(back.y() == Approx(out.north_m).margin(1e-3));
    }
  }
}

TEST_CASE("A neighbour's cluster does not move the filter; a run of them restarts it", "[track][world]") {
  FusionConfig config;
  WorldFilter filter;
  const FrameGeometry geo = frame_geometry(ego_at(0, 0, 0), 0.0);
  for (std::uint32_t step = 1; step <= 20; ++step)
    world_filter_observe(filter, to_state_frame(geo, 80.0, 0.0), 80.0, step, kRate, geo.frame, config);
  const auto before = filter.x;
  // 25 m to the side: far outside the gate.
  const auto neighbour = to_state_frame(geo, 80.0, 25.0);
  CHECK(world_filter_distance(filter, neighbour, 80.0, 21, kRate, geo.frame, config) >
        config.position_gate_chi2);
  CHECK_FALSE(world_filter_observe(filter, neighbour, 80.0, 21, kRate, geo.frame, config));
  CHECK(filter.x == before);
  CHECK(filter.misses == 1);
  CHECK_FALSE(world_filter_observe(filter, neighbour, 80.0, 22, kRate, geo.frame, config));
  CHECK(world_filter_observe(filter, neighbour, 80.0, 23, kRate, geo.frame, config));  // the third restarts
  CHECK(filter.updates == 1);
  CHECK(filter.x[0] == Approx(neighbour[0]));
  CHECK(filter.x[1] == Approx(neighbour[1]));
}

TEST_CASE("Without an ego pose the filter runs in the radar frame and no world state is output",
          "[track][world]") {
  FusionConfig config;
  WorldFilter filter;
  const FrameGeometry geo = frame_geometry(usvt::EgoPose{}, 0.0);
  CHECK(geo.frame == StateFrame::kRadar);
  for (std::uint32_t step = 1; step <= 5; ++step)
    world_filter_observe(filter, to_state_frame(geo, 50.0, 3.0), 50.0, step, kRate, geo.frame, config);
  CHECK(filter.frame == StateFrame::kRadar);
  usvt::TrackWorld out;
  world_filter_fill(filter, 5, kRate, geo, config, out);
  CHECK_FALSE(out.valid);
  SECTION("the pose appearing restarts the filter in ENU") {
    const FrameGeometry enu = frame_geometry(ego_at(10, 10, 90), 0.0);
    CHECK(world_filter_observe(filter, to_state_frame(enu, 50.0, 3.0), 50.0, 6, kRate, enu.frame, config));
    CHECK(filter.frame == StateFrame::kEnu);
    CHECK(filter.updates == 1);
    CHECK(filter.x[0] == Approx(60.0));  // heading east: forward is +east, left is +north
    CHECK(filter.x[1] == Approx(13.0));
  }
}

TEST_CASE("An old world state is not output", "[track][world]") {
  FusionConfig config;
  WorldFilter filter;
  const FrameGeometry geo = frame_geometry(ego_at(0, 0, 0), 0.0);
  for (std::uint32_t step = 1; step <= 3; ++step)
    world_filter_observe(filter, to_state_frame(geo, 40.0, 0.0), 40.0, step, kRate, geo.frame, config);
  usvt::TrackWorld out;
  world_filter_fill(filter, 3 + static_cast<std::uint32_t>(config.coast_max_s * kRate), kRate, geo, config,
                    out);
  CHECK(out.valid);
  world_filter_fill(filter, 4 + static_cast<std::uint32_t>(config.coast_max_s * kRate), kRate, geo, config,
                    out);
  CHECK_FALSE(out.valid);
}
