// Radar points in the image through the shared camera model: hand-computed values with and without
// distortion, behind-camera and outside-image flags, non-finite points dropped and counted.

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "sync_test_util.hpp"
#include "usvt/geometry/camera_model.hpp"
#include "usvt/sync/radar_points.hpp"
#include "usvt/sync/synchronizer.hpp"

namespace usvt::sync {
namespace {

using test::kMs;

// With test_calibration(): camera X = -y, Y = 0.5 - z, Z = x - 1 for a radar point (x, y, z).
TEST_CASE("radar points project to hand-computed pixels without distortion", "[sync][projection]") {
  auto camera = geometry::CameraModel::from_calibration(test::test_calibration());
  REQUIRE(camera);
  std::vector<RadarPoint> points = {
      test::radar_point(11.0F, 1.0F, 0.5F),   // camera (-1, 0, 10): u = 500 - 50, v = 400
      test::radar_point(11.0F, 0.0F, 0.0F),   // camera (0, 0.5, 10): u = 500, v = 425
      test::radar_point(0.5F, 0.0F, 0.0F),    // Z = -0.5: behind
      test::radar_point(11.0F, 20.0F, 0.0F),  // u = 500 - 1000: outside
  };
  const PointStats stats = prepare_radar_points(points, nullptr, &*camera);
  REQUIRE(points.size() == 4);
  CHECK(points[0].u_px == Approx(450.0F));
  CHECK(points[0].v_px == Approx(400.0F));
  CHECK(points[1].u_px == Approx(500.0F));
  CHECK(points[1].v_px == Approx(425.0F));
  CHECK((points[0].flags & kPointHasUv) != 0);
  CHECK((points[2].flags & kPointBehindCamera) != 0);
  CHECK((points[3].flags & kPointOutsideImage) != 0);
  CHECK(stats.in_image == 2);
  CHECK(stats.behind_camera == 1);
  CHECK(stats.outside_image == 1);
}

TEST_CASE("radar points project to hand-computed pixels with distortion", "[sync][projection]") {
  Calibration calib = test::test_calibration();
  calib.distortion = {-0.1, 0.0, 0.01, 0.02, 0.0};
  auto camera = geometry::CameraModel::from_calibration(calib);
  REQUIRE(camera);
  std::vector<RadarPoint> points = {test::radar_point(11.0F, 1.0F, 0.5F)};
  (void)prepare_radar_points(points, nullptr, &*camera);
  // x = -0.1, y = 0, r2 = 0.01: x' = -0.1 (1 - 0.001) + 0.02 (0.01 + 0.02) = -0.0993, y' = 0.01 * 0.01 =
  // 1e-4.
  CHECK(points[0].u_px == Approx(500.0 + 500.0 * -0.0993).margin(1e-3));
  CHECK(points[0].v_px == Approx(400.0 + 500.0 * 1e-4).margin(1e-3));
}

TEST_CASE("non-finite points are dropped and counted, the rest keep their order", "[sync][projection]") {
  Synchronizer sync(SyncConfig{});
  REQUIRE(sync.set_calibration(test::test_calibration()).is_ok());
  sync.set_expected_streams(false, false, false);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  RadarScan scan = test::radar_scan(1, 100 * kMs, 0);
  scan.points = {test::radar_point(11.0F, 0.0F, 0.0F), test::radar_point(nan, 0.0F, 0.0F),
                 test::radar_point(12.0F, std::numeric_limits<float>::infinity(), 0.0F),
                 test::radar_point(13.0F, 0.0F, 0.0F, nan), test::radar_point(14.0F, 0.0F, 0.0F)};
  sync.set_expected_streams(true, false, false);
  sync.push_radar(scan);
  sync.push_camera(test::camera_frame(1, 100 * kMs));
  sync.mark_end_of_stream(Stream::kRadar);
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 1);
  REQUIRE(frames[0].points.size() == 2);
  CHECK(frames[0].points[0].x_m == 11.0F);
  CHECK(frames[0].points[1].x_m == 14.0F);
  CHECK(sync.counters().non_finite_points_dropped == 3);
  CHECK(sync.counters().points_in_image == 2);
  CHECK(frames[0].calibration_revision == 1);
}

TEST_CASE("frames before any calibration are released unprojected and flagged", "[sync][projection]") {
  Synchronizer sync(SyncConfig{});
  sync.set_expected_streams(true, false, false);
  RadarScan scan = test::radar_scan(1, 100 * kMs);
  scan.points[0].u_px = 7.0F;
  scan.points[0].flags = kPointHasUv;  // from the file: not trusted without a calibration
  sync.push_radar(scan);
  sync.push_camera(test::camera_frame(1, 100 * kMs));
  sync.mark_end_of_stream(Stream::kRadar);
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 1);
  CHECK((frames[0].flags & kSyncNoCalibration) != 0);
  CHECK((frames[0].points[0].flags & kPointHasUv) == 0);
  CHECK(frames[0].calibration_revision == 0);
}

}  // namespace
}  // namespace usvt::sync
