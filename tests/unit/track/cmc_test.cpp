// Camera-motion compensation from the ego attitude: the homography K R K^-1, its affine, and the mode switch.
#include <catch2/catch.hpp>

#include <cmath>

#include "usvt/common/config.hpp"
#include "usvt/track/cmc.hpp"
#include "usvt/track/config.hpp"

using namespace usvt::track;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kF = 800.0, kCx = 960.0, kCy = 540.0;
// A narrow lens (27 deg across 1920 px): over it a rotation is almost an affine.
constexpr double kNarrowF = 4000.0;

// 1920x1080, f = 800 px, camera looking along the body's forward axis (the simulator's rig).
usvt::Calibration forward_camera(double f = kF) {
  usvt::Calibration c;
  c.source = "test";
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  c.camera_matrix = {f, 0, kCx, 0, f, kCy, 0, 0, 1};
  // radar (= body, FLU) -> optical (x right = -y, y down = -z, z forward = x)
  c.radar_to_camera = {0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1};
  return c;
}

usvt::EgoPose attitude(double yaw, double pitch, double roll) {
  usvt::EgoPose p;
  p.yaw_deg = yaw;
  p.pitch_deg = pitch;
  p.roll_deg = roll;
  p.attitude_valid = true;
  return p;
}

CameraRotationModel model(double radar_yaw = 0.0, double f = kF) {
  auto m = camera_rotation_model(forward_camera(f), radar_yaw);
  REQUIRE(m);
  return *m;
}

Eigen::Vector2d moved(const CameraRotationModel& m, const usvt::EgoPose& a, const usvt::EgoPose& b, double u,
                      double v) {
  return apply_homography(attitude_homography(m, a, b), {u, v});
}

double tan_deg(double d) {
  return std::tan(d * kPi / 180.0);
}

}  // namespace

TEST_CASE("No attitude change gives the identity homography and affine", "[track][cmc]") {
  const auto m = model();
  const auto a = attitude(37.0, 2.0, -1.5);
  const Eigen::Matrix3d h = attitude_homography(m, a, a);
  CHECK(h.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  const auto affine = affine_from_homography(h, 1920, 1080);
  const std::array<double, 6> identity{1, 0, 0, 0, 1, 0};
  for (std::size_t i = 0; i < 6; ++i)
    CHECK(affine[i] == Approx(identity[i]).margin(1e-9));
}

TEST_CASE("A turn to starboard moves the principal point left by f tan(dyaw)", "[track][cmc]") {
  const auto m = model();
  const Eigen::Vector2d p = moved(m, attitude(10.0, 0, 0), attitude(12.0, 0, 0), kCx, kCy);
  CHECK(p.x() == Approx(kCx - kF * tan_deg(2.0)).margin(1e-6));  // 932.063 px
  CHECK(p.y() == Approx(kCy).margin(1e-6));
  // Off the centre along the horizon: the bearing shifts by the yaw.
  const Eigen::Vector2d q = moved(m, attitude(10.0, 0, 0), attitude(12.0, 0, 0), kCx + 400.0, kCy);
  CHECK(q.x() == Approx(kCx + kF * std::tan(std::atan(400.0 / kF) - 2.0 * kPi / 180.0)).margin(1e-6));
  CHECK(q.y() == Approx(kCy).margin(1e-6));
  SECTION("through a narrow lens its affine is close to a pure shift") {
    const auto narrow = model(0.0, kNarrowF);
    const auto affine = affine_from_homography(
        attitude_homography(narrow, attitude(10, 0, 0), attitude(12, 0, 0)), 1920, 1080);
    const double shift = kNarrowF * tan_deg(2.0);  // 139.7 px
    CHECK(affine[2] + affine[0] * kCx + affine[1] * kCy == Approx(kCx - shift).margin(0.03 * shift));
    CHECK(affine[0] == Approx(1.0).margin(0.01));
    CHECK(affine[4] == Approx(1.0).margin(0.01));
  }
  SECTION("through the wide lens its affine removes most of the motion, not all") {
    // 100 deg across: a yaw moves the image edges 2.4 times as far as the centre, which no affine holds.
    const Eigen::Matrix3d h = attitude_homography(m, attitude(10, 0, 0), attitude(10.2, 0, 0));
    const auto a = affine_from_homography(h, 1920, 1080);
    double affine_error = 0.0, no_compensation = 0.0;
    for (int i = 0; i <= 8; ++i) {
      for (int j = 0; j <= 8; ++j) {
        const Eigen::Vector2d grid(240.0 * i, 135.0 * j);
        const Eigen::Vector2d truth = apply_homography(h, grid);
        const Eigen::Vector2d by_affine(a[0] * grid.x() + a[1] * grid.y() + a[2],
                                        a[3] * grid.x() + a[4] * grid.y() + a[5]);
        affine_error += (by_affine - truth).norm();
        no_compensation += (grid - truth).norm();
      }
    }
    CHECK(affine_error < 0.5 * no_compensation);
    CHECK(affine_error > 0.05 * no_compensation);
  }
}

TEST_CASE("Bow up moves the principal point down by f tan(dpitch)", "[track][cmc]") {
  const auto m = model();
  const Eigen::Vector2d p = moved(m, attitude(0, 0.5, 0), attitude(0, 1.5, 0), kCx, kCy);
  CHECK(p.x() == Approx(kCx).margin(1e-6));
  CHECK(p.y() == Approx(kCy + kF * tan_deg(1.0)).margin(1e-6));  // 553.96 px
}

TEST_CASE("Roll rotates the image about the principal point", "[track][cmc]") {
  const auto m = model();
  const double roll = 3.0, d = 300.0;
  const double c = std::cos(roll * kPi / 180.0), s = std::sin(roll * kPi / 180.0);
  const auto before = attitude(90.0, 0, 0), after = attitude(90.0, 0, roll);
  const Eigen::Vector2d centre = moved(m, before, after, kCx, kCy);
  CHECK(centre.x() == Approx(kCx).margin(1e-9));
  CHECK(centre.y() == Approx(kCy).margin(1e-9));
  // Starboard down: the horizon on the right rises in the image (v down).
  const Eigen::Vector2d right = moved(m, before, after, kCx + d, kCy);
  CHECK(right.x() == Approx(kCx + d * c).margin(1e-6));
  CHECK(right.y() == Approx(kCy - d * s).margin(1e-6));
  const Eigen::Vector2d below = moved(m, before, after, kCx, kCy + d);
  CHECK(below.x() == Approx(kCx + d * s).margin(1e-6));
  CHECK(below.y() == Approx(kCy + d * c).margin(1e-6));
  SECTION("the affine holds the rotation") {
    const auto affine = affine_from_homography(attitude_homography(m, before, after), 1920, 1080);
    CHECK(affine[0] == Approx(c).margin(1e-6));
    CHECK(affine[1] == Approx(s).margin(1e-6));
    CHECK(affine[3] == Approx(-s).margin(1e-6));
    CHECK(affine[4] == Approx(c).margin(1e-6));
  }
}

TEST_CASE("Yaw wraps around at +-180 and 0/360 deg", "[track][cmc]") {
  const auto m = model();
  const double expected = kCx - kF * tan_deg(1.0);
  CHECK(moved(m, attitude(179.5, 0, 0), attitude(-179.5, 0, 0), kCx, kCy).x() ==
        Approx(expected).margin(1e-6));
  CHECK(moved(m, attitude(359.5, 0, 0), attitude(0.5, 0, 0), kCx, kCy).x() == Approx(expected).margin(1e-6));
  CHECK(moved(m, attitude(-179.5, 0, 0), attitude(179.5, 0, 0), kCx, kCy).x() ==
        Approx(kCx + kF * tan_deg(1.0)).margin(1e-6));
}

TEST_CASE("The radar's yaw in the body turns body pitch into camera roll for a side-looking camera",
          "[track][cmc]") {
  // Radar (and camera, looking along radar x) turned 90 deg to port: bow up rolls the camera's image.
  const auto m = model(90.0);
  const auto before = attitude(0, 0, 0), after = attitude(0, 2.0, 0);
  const Eigen::Vector2d centre = moved(m, before, after, kCx, kCy);
  CHECK(centre.x() == Approx(kCx).margin(1e-9));
  CHECK(centre.y() == Approx(kCy).margin(1e-9));
  const Eigen::Vector2d right = moved(m, before, after, kCx + 300.0, kCy);  // towards the bow
  CHECK(right.y() > kCy + 10.0);  // bow up: the horizon towards the bow sinks in the image
}

TEST_CASE("Calibrations the homography cannot use are refused with the reason", "[track][cmc]") {
  auto c = forward_camera();
  c.image_width_px = 0;
  auto m = camera_rotation_model(c, 0.0);
  REQUIRE_FALSE(m);
  CHECK(m.status().message().find("image size") != std::string::npos);
  c = forward_camera();
  c.radar_to_camera[0] = 2.0;
  m = camera_rotation_model(c, 0.0);
  REQUIRE_FALSE(m);
  CHECK(m.status().message().find("rotation") != std::string::npos);
  c = forward_camera();
  c.camera_matrix[0] = 0.0;
  CHECK_FALSE(camera_rotation_model(c, 0.0));
  CHECK_FALSE(camera_rotation_model(forward_camera(), std::nan("")));
}

TEST_CASE("Mode image passes the detector's estimate through unchanged", "[track][cmc]") {
  CmcConfig config;  // default: image
  CameraMotionSelector cmc(config);
  REQUIRE(cmc.set_camera(forward_camera()).is_ok());
  usvt::GlobalMotion image;
  image.valid = true;
  image.affine = {1.001, 0.002, 3.5, -0.002, 0.999, -1.25};
  const auto pose = attitude(0, 0, 0);
  const auto out = cmc.select(image, pose);
  CHECK(out.valid);
  CHECK(out.affine == image.affine);
  const auto invalid = cmc.select(usvt::GlobalMotion{}, pose);
  CHECK_FALSE(invalid.valid);
  CHECK(cmc.counters().image_used == 1);
  CHECK(cmc.counters().no_compensation == 1);
  CHECK_FALSE(cmc.needs_attitude());
}

TEST_CASE("Mode off never compensates", "[track][cmc]") {
  CmcConfig config;
  config.mode = CmcMode::kOff;
  CameraMotionSelector cmc(config);
  usvt::GlobalMotion image;
  image.valid = true;
  image.affine = {1, 0, 5, 0, 1, 0};
  CHECK_FALSE(cmc.select(image, nullptr).valid);
  CHECK(cmc.counters().no_compensation == 1);
}

TEST_CASE("Mode image_then_imu falls back to the attitude when the image estimate is invalid",
          "[track][cmc]") {
  CmcConfig config;
  config.mode = CmcMode::kImageThenImu;
  CameraMotionSelector cmc(config);
  REQUIRE(cmc.needs_attitude());
  REQUIRE(cmc.set_camera(forward_camera(kNarrowF)).is_ok());
  usvt::GlobalMotion image;
  image.valid = true;
  image.affine = {1, 0, 7, 0, 1, 0};
  const usvt::GlobalMotion featureless;  // invalid
  // Frame 1: no previous attitude, no image estimate: nothing.
  CHECK_FALSE(cmc.select(featureless, attitude(10, 0, 0)).valid);
  CHECK(cmc.counters().imu_unavailable == 1);
  // Frame 2: image valid: it is used as is.
  auto out = cmc.select(image, attitude(11, 0, 0));
  CHECK(out.affine == image.affine);
  // Frame 3: featureless: the yaw change since frame 2 (1 deg to starboard) is used.
  out = cmc.select(featureless, attitude(12, 0, 0));
  REQUIRE(out.valid);
  CHECK(out.affine[2] + out.affine[0] * kCx + out.affine[1] * kCy ==
        Approx(kCx - kNarrowF * tan_deg(1.0)).margin(0.03 * kNarrowF * tan_deg(1.0)));
  CHECK(cmc.counters().imu_fallback == 1);
  CHECK(cmc.counters().imu_used == 1);
  CHECK(cmc.counters().image_used == 1);
  // Frame 4: no attitude either: no compensation, counted.
  usvt::EgoPose none;
  CHECK_FALSE(cmc.select(featureless, none).valid);
  CHECK(cmc.counters().imu_unavailable == 2);
  // Frame 5: the previous attitude was lost with frame 4.
  CHECK_FALSE(cmc.select(featureless, attitude(13, 0, 0)).valid);
  CHECK(cmc.counters().no_compensation == 3);
  CHECK(cmc.counters().frames == 5);
}

TEST_CASE("Mode imu refuses an implausible attitude jump and needs a camera", "[track][cmc]") {
  CmcConfig config;
  config.mode = CmcMode::kImu;
  config.max_rotation_deg = 5.0;
  CameraMotionSelector without_camera(config);
  (void)without_camera.select(usvt::GlobalMotion{}, attitude(0, 0, 0));
  CHECK_FALSE(without_camera.select(usvt::GlobalMotion{}, attitude(1, 0, 0)).valid);
  CHECK(without_camera.counters().imu_unavailable == 2);

  CameraMotionSelector cmc(config);
  REQUIRE(cmc.set_camera(forward_camera(kNarrowF)).is_ok());
  usvt::GlobalMotion image;
  image.valid = true;
  (void)cmc.select(image, attitude(0, 0, 0));
  CHECK_FALSE(cmc.select(image, attitude(30, 0, 0)).valid);  // 30 deg in one frame
  CHECK(cmc.counters().imu_rejected == 1);
  const auto out = cmc.select(image, attitude(30, 0.5, 0));  // the next change is plausible again
  REQUIRE(out.valid);
  CHECK(out.affine[5] + out.affine[3] * kCx + out.affine[4] * kCy ==
        Approx(kCy + kNarrowF * tan_deg(0.5)).margin(0.03 * kNarrowF * tan_deg(0.5)));
  CHECK(cmc.counters().image_used == 0);
  usvt::EgoPose nan_pose = attitude(std::nan(""), 0, 0);
  CHECK_FALSE(cmc.select(image, nan_pose).valid);
  CHECK(cmc.counters().imu_unavailable == 2);
  cmc.reset();
  CHECK_FALSE(cmc.select(image, attitude(30, 0.5, 0)).valid);
}

TEST_CASE("track.cmc keys are read and checked", "[track][cmc][config]") {
  auto reader = usvt::config::ConfigReader::from_string(
      "track:\n  tracker: botsort\n  cmc:\n    mode: image_then_imu\n    radar_yaw_in_body_deg: 2.5\n"
      "    max_rotation_deg: 4\n",
      "inline");
  REQUIRE(reader);
  const TrackerConfig c = load_tracker_config(*reader);
  REQUIRE(reader->finish().is_ok());
  CHECK(c.cmc.mode == CmcMode::kImageThenImu);
  CHECK(c.cmc.radar_yaw_in_body_deg == 2.5);
  CHECK(c.cmc.max_rotation_deg == 4.0);
  SECTION("default is image") {
    auto plain = usvt::config::ConfigReader::from_string("track:\n  tracker: botsort\n", "inline");
    REQUIRE(plain);
    CHECK(load_tracker_config(*plain).cmc.mode == CmcMode::kImage);
  }
  SECTION("an unknown mode names the key") {
    auto bad = usvt::config::ConfigReader::from_string("track:\n  tracker: botsort\n  cmc:\n    mode: gyro\n",
                                                       "inline");
    REQUIRE(bad);
    (void)load_tracker_config(*bad);
    const auto s = bad->finish();
    REQUIRE_FALSE(s.is_ok());
    CHECK(s.message().find("track.cmc.mode") != std::string::npos);
  }
}

TEST_CASE("Body rates give the turn of the attitude change, used when both frames carry them",
          "[track][cmc]") {
  const CameraRotationModel m = model();
  constexpr double kDt = 0.1;                        // s between the frames
  const double yaw_rate = -2.0 * kPi / 180.0 / kDt;  // starboard: yaw up, about body z (up) negative
  auto with_rates = [&](usvt::EgoPose p, std::int64_t stamp_ns) {
    p.angular_velocity_radps[2] = yaw_rate;
    p.rates_valid = true;
    p.stamp_ns = stamp_ns;
    return p;
  };
  const usvt::EgoPose before = with_rates(attitude(10.0, 0, 0), 1'000'000'000);
  const usvt::EgoPose after = with_rates(attitude(12.0, 0, 0), 1'100'000'000);
  REQUIRE(rates_usable(before, after));
  const Eigen::Matrix3d from_rates = camera_rotation_from_rates(m.body_to_camera, before, after);
  const Eigen::Matrix3d from_attitude = camera_rotation_between(m.body_to_camera, before, after);
  CHECK((from_rates - from_attitude).norm() < 1e-9);

  // Not usable: a frame without rates or without a stamp, frames out of order or too far apart.
  usvt::EgoPose no_rates = after;
  no_rates.rates_valid = false;
  CHECK_FALSE(rates_usable(before, no_rates));
  usvt::EgoPose no_stamp = after;
  no_stamp.stamp_ns = 0;
  CHECK_FALSE(rates_usable(before, no_stamp));
  CHECK_FALSE(rates_usable(after, before));
  usvt::EgoPose late = after;
  late.stamp_ns = before.stamp_ns + kMaxRateIntervalNs + 1;
  CHECK_FALSE(rates_usable(before, late));

  // The selector takes the rates when it can and counts it; the attitude difference otherwise.
  CmcConfig config;
  config.mode = CmcMode::kImu;
  CameraMotionSelector cmc(config);
  REQUIRE(cmc.set_camera(forward_camera(kF)).is_ok());
  (void)cmc.select(usvt::GlobalMotion{}, before);
  const usvt::GlobalMotion turned = cmc.select(usvt::GlobalMotion{}, after);
  REQUIRE(turned.valid);
  CHECK(cmc.counters().imu_from_rates == 1);
  const auto expected =
      affine_from_homography(attitude_homography(m, before, after), m.width_px, m.height_px);
  for (std::size_t i = 0; i < expected.size(); ++i)
    CHECK(turned.affine[i] == Approx(expected[i]).margin(1e-6));
  (void)cmc.select(usvt::GlobalMotion{}, no_rates);
  CHECK(cmc.counters().imu_from_rates == 1);
  CHECK(cmc.counters().imu_used == 2);
}
