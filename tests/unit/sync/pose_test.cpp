// Ego pose: WGS-84 -> ECEF -> ENU, attitude interpolation across the heading wrap-around, velocity sources,
// extrapolation flags, and doppler compensation with the ego velocity.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "sync_test_util.hpp"
#include "usvt/sync/ego_pose.hpp"
#include "usvt/sync/radar_points.hpp"
#include "usvt/sync/synchronizer.hpp"

namespace usvt::sync {
namespace {

using test::kMs;

TEST_CASE("WGS-84 geodetic to ECEF matches the ellipsoid's axes", "[sync][pose]") {
  const Eigen::Vector3d equator = geodetic_to_ecef(0.0, 0.0, 0.0);
  CHECK(equator.x() == Approx(6378137.0).margin(1e-6));
  CHECK(equator.y() == Approx(0.0).margin(1e-6));
  const Eigen::Vector3d pole = geodetic_to_ecef(90.0, 0.0, 0.0);
  CHECK(pole.z() == Approx(6356752.314245).margin(1e-3));  // semi-minor axis
  const Eigen::Vector3d raised = geodetic_to_ecef(0.0, 90.0, 100.0);
  CHECK(raised.y() == Approx(6378237.0).margin(1e-6));
}

TEST_CASE("ENU offsets of nearby fixes have the known lengths of a degree", "[sync][pose]") {
  const LocalEnuFrame frame(30.0, 120.0, 10.0);
  const Eigen::Vector3d anchor = frame.to_enu(30.0, 120.0, 10.0);
  CHECK(anchor.norm() == Approx(0.0).margin(1e-6));
  // One degree of longitude at 30 deg is 96.486 km; of latitude around 30 deg 110.852 km.
  const Eigen::Vector3d east = frame.to_enu(30.0, 120.001, 10.0);
  CHECK(east.x() == Approx(96.486).margin(0.01));
  CHECK(east.y() == Approx(0.0).margin(0.01));
  const Eigen::Vector3d north = frame.to_enu(30.001, 120.0, 10.0);
  CHECK(north.y() == Approx(110.852).margin(0.01));
  CHECK(north.x() == Approx(0.0).margin(1e-6));
  const Eigen::Vector3d up = frame.to_enu(30.0, 120.0, 15.0);
  CHECK(up.z() == Approx(5.0).margin(1e-6));
}

TEST_CASE("attitude angles survive the round trip through a quaternion", "[sync][pose]") {
  double yaw = 0, pitch = 0, roll = 0;
  quaternion_to_attitude(attitude_to_quaternion(123.0, 5.0, -3.0), yaw, pitch, roll);
  CHECK(yaw == Approx(123.0));
  CHECK(pitch == Approx(5.0));
  CHECK(roll == Approx(-3.0));
  // Heading 0 points the body's x axis north.
  const Eigen::Vector3d forward = attitude_to_quaternion(0.0, 0.0, 0.0) * Eigen::Vector3d::UnitX();
  CHECK(forward.y() == Approx(1.0));
  const Eigen::Vector3d nose = attitude_to_quaternion(90.0, 10.0, 0.0) * Eigen::Vector3d::UnitX();
  CHECK(nose.x() == Approx(std::cos(10.0 * M_PI / 180.0)));
  CHECK(nose.z() == Approx(std::sin(10.0 * M_PI / 180.0)));  // pitch up raises the nose
}

TEST_CASE("heading interpolation crosses north the short way", "[sync][pose]") {
  SyncConfig config;
  EgoPoseEstimator pose(config);
  REQUIRE(pose.add_imu(test::imu_sample(0, 350.0, 2.0, -1.0)));
  REQUIRE(pose.add_imu(test::imu_sample(100 * kMs, 10.0, 2.0, -1.0)));
  const PoseEstimate mid = pose.estimate(50 * kMs);
  REQUIRE(mid.pose.attitude_valid);
  CHECK(std::abs(angle_difference_deg(mid.pose.yaw_deg, 0.0)) < 1e-6);
  CHECK(mid.pose.pitch_deg == Approx(2.0).margin(1e-6));
  CHECK(mid.pose.roll_deg == Approx(-1.0).margin(1e-6));
  CHECK_FALSE(mid.extrapolated);
  const PoseEstimate quarter = pose.estimate(25 * kMs);
  CHECK(quarter.pose.yaw_deg == Approx(355.0).margin(1e-6));
  CHECK(pose.estimate(75 * kMs).pose.yaw_deg == Approx(5.0).margin(1e-6));

  SECTION("and the other way round") {
    EgoPoseEstimator back(config);
    REQUIRE(back.add_imu(test::imu_sample(0, 5.0)));
    REQUIRE(back.add_imu(test::imu_sample(100 * kMs, 345.0)));
    CHECK(back.estimate(50 * kMs).pose.yaw_deg == Approx(355.0).margin(1e-6));
  }
}

TEST_CASE("angle helpers wrap into their ranges", "[sync][pose]") {
  CHECK(wrap_0_360(-10.0) == Approx(350.0));
  CHECK(wrap_0_360(725.0) == Approx(5.0));
  CHECK(angle_difference_deg(10.0, 350.0) == Approx(20.0));
  CHECK(angle_difference_deg(350.0, 10.0) == Approx(-20.0));
  CHECK(angle_difference_deg(180.0, 0.0) == Approx(180.0));
}

TEST_CASE("poses outside the sample span are extrapolated and flagged, then invalid", "[sync][pose]") {
  SyncConfig config;
  config.max_extrapolation_ns = 500 * kMs;
  EgoPoseEstimator pose(config);
  GpsFix a = test::gps_fix(0, 30.0, 120.0);
  a.ground_speed_mps = 2.0;
  a.true_heading_deg = 90.0;
  GpsFix b = test::gps_fix(100 * kMs, 30.0, 120.0 + 0.2 / 96486.0);  // 0.2 m east
  b.ground_speed_mps = 2.0;
  b.true_heading_deg = 90.0;
  REQUIRE(pose.add_gps(a));
  REQUIRE(pose.add_gps(b));
  REQUIRE(pose.add_imu(test::imu_sample(100 * kMs, 90.0)));

  const PoseEstimate inside = pose.estimate(50 * kMs);
  CHECK(inside.pose.east_m == Approx(0.1).margin(1e-3));
  CHECK(inside.pose.velocity_east_mps == Approx(2.0).margin(1e-9));
  CHECK(inside.extrapolated);  // the attitude at 50 ms is held from the sample at 100 ms

  const PoseEstimate ahead = pose.estimate(400 * kMs);
  REQUIRE(ahead.pose.position_valid);
  CHECK(ahead.extrapolated);
  CHECK(ahead.pose.east_m == Approx(0.2 + 2.0 * 0.3).margin(1e-3));  // last fix + velocity * 0.3 s
  CHECK(ahead.pose.attitude_valid);

  const PoseEstimate far = pose.estimate(700 * kMs);
  CHECK_FALSE(far.pose.position_valid);
  CHECK_FALSE(far.pose.attitude_valid);
}

TEST_CASE("velocity from GPS positions is the least-squares slope over the window", "[sync][pose]") {
  SyncConfig config;
  config.velocity_source = VelocitySource::kGpsPosition;
  config.gps_velocity_window_ns = 1000 * kMs;
  EgoPoseEstimator pose(config);
  for (int i = 0; i <= 20; ++i) {
    // 1.5 m/s north, alternating +-0.3 m noise east.
    const double north_m = 1.5 * 0.1 * i;
    const double east_m = (i % 2 == 0) ? 0.3 : -0.3;
    REQUIRE(pose.add_gps(test::gps_fix(i * 100 * kMs, 30.0 + north_m / 110852.0, 120.0 + east_m / 96486.0)));
  }
  const PoseEstimate p = pose.estimate(1000 * kMs);
  REQUIRE(p.velocity_valid);
  CHECK(p.pose.velocity_north_mps == Approx(1.5).margin(0.01));
  CHECK(std::abs(p.pose.velocity_east_mps) < 0.25);
}

TEST_CASE("velocity from the IMU is its body velocity turned into ENU", "[sync][pose]") {
  SyncConfig config;
  config.velocity_source = VelocitySource::kImu;
  EgoPoseEstimator pose(config);
  ImuSample s = test::imu_sample(0, 90.0);  // facing east
  s.linear_velocity_mps[0] = 3.0;
  REQUIRE(pose.add_imu(s));
  s.stamp_ns = 100 * kMs;
  REQUIRE(pose.add_imu(s));
  const PoseEstimate p = pose.estimate(50 * kMs);
  REQUIRE(p.velocity_valid);
  CHECK(p.pose.velocity_east_mps == Approx(3.0));
  CHECK(p.pose.velocity_north_mps == Approx(0.0).margin(1e-9));
}

TEST_CASE("the first valid fix anchors ENU; invalid fixes are ignored", "[sync][pose]") {
  SyncConfig config;
  EgoPoseEstimator pose(config);
  GpsFix bad = test::gps_fix(0, std::nan(""), 120.0);
  CHECK_FALSE(pose.add_gps(bad));
  GpsFix no_fix = test::gps_fix(0, 31.0, 121.0);
  no_fix.valid = false;
  CHECK_FALSE(pose.add_gps(no_fix));
  REQUIRE(pose.add_gps(test::gps_fix(10 * kMs, 30.0, 120.0)));
  const PoseEstimate p = pose.estimate(10 * kMs);
  CHECK(p.pose.position_valid);
  CHECK(p.pose.east_m == Approx(0.0).margin(1e-9));
  CHECK(p.pose.north_m == Approx(0.0).margin(1e-9));
}

TEST_CASE("doppler of a static target compensates to zero with the ego velocity", "[sync][pose][radar]") {
  PoseEstimate pose;
  pose.pose.velocity_north_mps = 5.0;
  pose.pose.attitude_valid = true;
  pose.body_to_enu = attitude_to_quaternion(0.0, 0.0, 0.0);  // heading north, moving forward at 5 m/s
  const Eigen::Vector3d v = ego_velocity_in_radar(pose, 0.0);
  CHECK(v.x() == Approx(5.0));
  CHECK(v.y() == Approx(0.0).margin(1e-9));

  std::vector<RadarPoint> points = {
      test::radar_point(20.0F, 0.0F, 0.0F, -5.0F),
      test::radar_point(10.0F, 10.0F, 0.0F, static_cast<float>(-5.0 / std::sqrt(2.0))),
      test::radar_point(0.0F, -10.0F, 0.0F, 0.7F)};
  points[2].comp_velocity_mps = 0.7F;
  points[2].flags = kPointHasCompVelocity;  // the data's own value is kept
  const PointStats stats = prepare_radar_points(points, &v, nullptr);
  CHECK(stats.comp_velocity_computed == 2);
  CHECK(points[0].comp_velocity_mps == Approx(0.0).margin(1e-5));
  CHECK(points[1].comp_velocity_mps == Approx(0.0).margin(1e-5));
  CHECK(points[2].comp_velocity_mps == Approx(0.7));
  for (const auto& p : points)
    CHECK((p.flags & kPointHasCompVelocity) != 0);

  SECTION("a radar mounted turned left sees the forward motion on its right") {
    const Eigen::Vector3d turned = ego_velocity_in_radar(pose, 90.0);
    CHECK(turned.x() == Approx(0.0).margin(1e-9));
    CHECK(turned.y() == Approx(-5.0));
  }
}

TEST_CASE("synced frames carry the interpolated pose and compensated doppler", "[sync][pose]") {
  SyncConfig config;
  Synchronizer sync(config);
  REQUIRE(sync.set_calibration(test::test_calibration()).is_ok());
  GpsFix a = test::gps_fix(0, 30.0, 120.0);
  a.ground_speed_mps = 4.0;
  a.true_heading_deg = 0.0;
  GpsFix b = a;
  b.stamp_ns = 100 * kMs;
  b.latitude_deg += 0.4 / 110852.0;
  sync.push_gps(a);
  sync.push_gps(b);
  sync.push_imu(test::imu_sample(0, 358.0));
  sync.push_imu(test::imu_sample(100 * kMs, 2.0));
  RadarScan scan = test::radar_scan(1, 50 * kMs);
  scan.points[0].doppler_mps = -4.0F;  // static target dead ahead
  sync.push_radar(scan);
  sync.push_radar(test::radar_scan(2, 120 * kMs));
  sync.push_camera(test::camera_frame(1, 50 * kMs));
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 1);
  const SyncedFrame& f = frames[0];
  CHECK(f.ego.position_valid);
  CHECK(f.ego.attitude_valid);
  CHECK(f.ego.north_m == Approx(0.2).margin(2e-3));
  CHECK(std::abs(angle_difference_deg(f.ego.yaw_deg, 0.0)) < 1e-6);
  CHECK((f.flags & (kSyncPoseExtrapolated | kSyncNoPose)) == 0);
  CHECK((f.flags & kSyncCompVelocityComputed) != 0);
  REQUIRE(f.points.size() == 1);
  CHECK(f.points[0].comp_velocity_mps == Approx(0.0).margin(1e-4));
}

TEST_CASE("the pose carries the IMU body rates interpolated at its time, and that time", "[sync][pose]") {
  EgoPoseEstimator pose{SyncConfig{}};
  ImuSample a = test::imu_sample(0, 10.0);
  a.angular_velocity_radps[2] = 0.1;
  ImuSample b = test::imu_sample(100 * kMs, 12.0);
  b.angular_velocity_radps[2] = 0.3;
  REQUIRE(pose.add_imu(a));
  REQUIRE(pose.add_imu(b));
  const auto mid = pose.estimate(25 * kMs);
  CHECK(mid.pose.stamp_ns == 25 * kMs);
  REQUIRE(mid.pose.rates_valid);
  CHECK(mid.pose.angular_velocity_radps[2] == Approx(0.15).margin(1e-12));
  CHECK(mid.pose.angular_velocity_radps[0] == 0.0);

  // A sample without finite rates keeps its attitude but gives no rates.
  EgoPoseEstimator partial{SyncConfig{}};
  ImuSample c = test::imu_sample(200 * kMs, 14.0);
  c.angular_velocity_radps[1] = std::numeric_limits<double>::quiet_NaN();
  REQUIRE(partial.add_imu(a));
  REQUIRE(partial.add_imu(c));
  const auto between = partial.estimate(100 * kMs);
  CHECK(between.pose.attitude_valid);
  CHECK_FALSE(between.pose.rates_valid);
}

}  // namespace
}  // namespace usvt::sync
