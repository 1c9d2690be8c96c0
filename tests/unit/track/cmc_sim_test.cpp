// Camera-motion estimates against the simulator's true camera motion, per condition: the detector's
// image-based estimate (usvt::detect MotionEstimator on rendered frames), the IMU-based one (simulated IMU
// samples interpolated by usvt::sync's EgoPoseEstimator at the camera stamps, then CameraMotionSelector), and
// the same with the true attitude (the affine approximation alone). The truth is the homography K R K^-1 of
// the true camera rotation between consecutive frames (distant points). Errors are displacement errors of a
// 9 x 9 grid of image points [px]. Prints the table documented in docs/field-robustness.md.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "usvt/detect/motion.hpp"
#include "usvt/sim/render.hpp"
#include "usvt/sim/scenario.hpp"
#include "usvt/sim/sensors.hpp"
#include "usvt/sim/view.hpp"
#include "usvt/sim/world.hpp"
#include "usvt/sync/ego_pose.hpp"
#include "usvt/track/cmc.hpp"

using namespace usvt::track;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr int kGrid = 9;

struct Errors {
  std::vector<double> px;  // one entry per grid point and frame
  std::size_t frames = 0, valid_frames = 0;
  void add_frame(const std::array<double, 6>& affine, const Eigen::Matrix3d& truth, int w, int h,
                 bool valid) {
    ++frames;
    if (valid) ++valid_frames;
    for (int i = 0; i < kGrid; ++i) {
      for (int j = 0; j < kGrid; ++j) {
        const Eigen::Vector2d p(w * i / double(kGrid - 1), h * j / double(kGrid - 1));
        const Eigen::Vector2d q(affine[0] * p.x() + affine[1] * p.y() + affine[2],
                                affine[3] * p.x() + affine[4] * p.y() + affine[5]);
        px.push_back((q - apply_homography(truth, p)).norm());
      }
    }
  }
  [[nodiscard]] double quantile(double q) const {
    if (px.empty()) return NAN;
    std::vector<double> s = px;
    const auto k = static_cast<std::size_t>(q * double(s.size() - 1) + 0.5);
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    return s[k];
  }
  [[nodiscard]] double mean() const {
    double sum = 0.0;
    for (double v : px)
      sum += v;
    return px.empty() ? NAN : sum / double(px.size());
  }
  [[nodiscard]] double valid_share() const { return frames ? double(valid_frames) / double(frames) : 0.0; }
};

struct ConditionResult {
  std::string name;
  Errors none, image_valid, image_used, imu, imu_attitude, imu_true, image_then_imu, gyro;
  std::vector<double> dyaw_err_deg, dpitch_err_deg, droll_err_deg;  // IMU minus true attitude change
};

usvt::EgoPose true_attitude(const usvt::sim::Scenario& s, const usvt::sim::BodyPose& pose) {
  usvt::EgoPose p;
  p.yaw_deg = usvt::sim::heading_from_yaw_deg(s, pose.yaw_rad);
  p.pitch_deg = pose.pitch_rad * kRadToDeg;
  p.roll_deg = pose.roll_rad * kRadToDeg;
  p.attitude_valid = true;
  return p;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v)
    s += x * x;
  return v.empty() ? NAN : std::sqrt(s / double(v.size()));
}

struct Condition {
  std::string name;
  std::string preset;
  void (*modify)(usvt::sim::Scenario&) = nullptr;
  // Frames replaced by a flat grey image (a camera that sees nothing: lens covered, whiteout), in runs of
  // blank_run frames every blank_period frames (0: none).
  std::uint32_t blank_period = 0, blank_run = 0;
};

ConditionResult run_condition(const Condition& condition, std::uint32_t frames) {
  auto scenario = usvt::sim::preset(condition.preset);
  REQUIRE(scenario);
  usvt::sim::Scenario s = *scenario;
  if (condition.modify != nullptr) condition.modify(s);
  s.camera.width_px = 640;
  s.camera.height_px = 360;
  s.frames = frames;
  s.seed = 7;
  auto rig = usvt::sim::SensorRig::make(s);
  REQUIRE(rig);
  usvt::sim::Rng world_rng(usvt::sim::mix_seed(s.seed, 1));
  const auto world = usvt::sim::World::build(s, world_rng);
  usvt::sim::Rng droplet_rng(usvt::sim::mix_seed(s.seed, 2));
  const usvt::sim::Renderer renderer(s, world, *rig, usvt::sim::draw_droplets(s, droplet_rng),
                                     usvt::sim::mix_seed(s.seed, 3));
  const std::int64_t start_ns = 1'700'000'000'000'000'000LL;
  usvt::sim::Rng imu_rng(usvt::sim::mix_seed(s.seed, 4));
  usvt::sync::SyncConfig sync_config;
  usvt::sync::EgoPoseEstimator poses(sync_config);
  const std::vector<usvt::ImuSample> imu_samples = usvt::sim::simulate_imu(s, world, start_ns, imu_rng);
  for (const auto& sample : imu_samples)
    poses.add_imu(sample);
  std::size_t next_sample = 0;
  Eigen::Vector3d held_rate = Eigen::Vector3d::Zero();
  double previous_t = 0.0;

  usvt::detect::MotionEstimator estimator(usvt::detect::MotionConfig{});
  CmcConfig imu_config;
  imu_config.mode = CmcMode::kImu;
  CmcConfig fallback_config;
  fallback_config.mode = CmcMode::kImageThenImu;
  CameraMotionSelector imu(imu_config), imu_attitude(imu_config), imu_true(imu_config),
      fallback(fallback_config);
  for (auto* sel : {&imu, &imu_attitude, &imu_true, &fallback})
    REQUIRE(sel->set_camera(rig->calibration()).is_ok());
  CameraRotationModel camera = *camera_rotation_model(rig->calibration(), 0.0);

  ConditionResult r;
  r.name = condition.name;
  const int w = s.camera.width_px, h = s.camera.height_px;
  Eigen::Matrix3d previous_w_to_cam;
  usvt::EgoPose previous_imu, previous_true;
  for (std::uint32_t f = 1; f <= frames; ++f) {
    const double t = (f - 1) / s.camera.fps;
    const auto view = usvt::sim::compute_frame_view(world, *rig, s, f, t);
    cv::Mat image = renderer.render(view);
    if (condition.blank_period > 0 &&
        (f - 1) % condition.blank_period >= condition.blank_period - condition.blank_run)
      image.setTo(cv::Scalar(128, 128, 128));
    const usvt::GlobalMotion image_motion =
        estimator.update_bgr(image.data, image.cols, image.rows, static_cast<int>(image.step[0]), 1.0);
    const auto estimate = poses.estimate(start_ns + static_cast<std::int64_t>(std::llround(t * 1e9)));
    const usvt::EgoPose imu_pose = estimate.pose;
    const usvt::EgoPose truth_pose = true_attitude(s, view.ego.pose);
    const usvt::GlobalMotion from_imu = imu.select(image_motion, imu_pose);  // body rates (sync's pose)
    usvt::EgoPose attitude_only = imu_pose;
    attitude_only.rates_valid = false;
    const usvt::GlobalMotion from_attitude = imu_attitude.select(image_motion, attitude_only);
    const usvt::GlobalMotion from_true = imu_true.select(image_motion, truth_pose);
    const usvt::GlobalMotion chosen = fallback.select(image_motion, imu_pose);
    const Eigen::Matrix3d w_to_cam = rig->world_to_camera(view.ego.pose).linear();
    // Body rates of the IMU samples integrated from the previous frame's time to this one's, each rate held
    // until the next sample (R_now<-previous of the body).
    Eigen::Matrix3d gyro_body = Eigen::Matrix3d::Identity();
    const auto turn = [&gyro_body](const Eigen::Vector3d& omega, double dt) {
      if (omega.norm() > 0.0 && dt > 0.0)
        gyro_body = Eigen::AngleAxisd(-omega.norm() * dt, omega.normalized()).toRotationMatrix() * gyro_body;
    };
    const auto sample_time_s = [&](std::size_t i) {
      return double(imu_samples[i].stamp_ns - start_ns) * 1e-9;
    };
    double segment_start = previous_t;
    while (next_sample < imu_samples.size() && sample_time_s(next_sample) <= t) {
      turn(held_rate, sample_time_s(next_sample) - segment_start);
      const auto& w_body = imu_samples[next_sample].angular_velocity_radps;
      held_rate = Eigen::Vector3d(w_body[0], w_body[1], w_body[2]);
      segment_start = sample_time_s(next_sample);
      ++next_sample;
    }
    turn(held_rate, t - segment_start);
    previous_t = t;
    if (f > 1) {
      const Eigen::Matrix3d rotation = w_to_cam * previous_w_to_cam.transpose();
      Eigen::Matrix3d truth = camera.intrinsics * rotation * camera.intrinsics.inverse();
      truth /= truth(2, 2);
      const std::array<double, 6> identity{1, 0, 0, 0, 1, 0};
      r.none.add_frame(identity, truth, w, h, true);
      if (image_motion.valid) r.image_valid.add_frame(image_motion.affine, truth, w, h, true);
      r.image_used.add_frame(image_motion.valid ? image_motion.affine : identity, truth, w, h,
                             image_motion.valid);
      r.imu.add_frame(from_imu.valid ? from_imu.affine : identity, truth, w, h, from_imu.valid);
      r.imu_attitude.add_frame(from_attitude.valid ? from_attitude.affine : identity, truth, w, h,
                               from_attitude.valid);
      r.imu_true.add_frame(from_true.valid ? from_true.affine : identity, truth, w, h, from_true.valid);
      r.image_then_imu.add_frame(chosen.valid ? chosen.affine : identity, truth, w, h, chosen.valid);
      const Eigen::Matrix3d gyro_camera =
          camera.body_to_camera * gyro_body * camera.body_to_camera.transpose();
      Eigen::Matrix3d gyro_h = camera.intrinsics * gyro_camera * camera.intrinsics.inverse();
      gyro_h /= gyro_h(2, 2);
      r.gyro.add_frame(affine_from_homography(gyro_h, w, h), truth, w, h, true);
      r.dyaw_err_deg.push_back(usvt::sync::angle_difference_deg(imu_pose.yaw_deg, previous_imu.yaw_deg) -
                               usvt::sync::angle_difference_deg(truth_pose.yaw_deg, previous_true.yaw_deg));
      r.dpitch_err_deg.push_back((imu_pose.pitch_deg - previous_imu.pitch_deg) -
                                 (truth_pose.pitch_deg - previous_true.pitch_deg));
      r.droll_err_deg.push_back((imu_pose.roll_deg - previous_imu.roll_deg) -
                                (truth_pose.roll_deg - previous_true.roll_deg));
    }
    previous_w_to_cam = w_to_cam;
    previous_imu = imu_pose;
    previous_true = truth_pose;
  }
  // Every IMU estimate after the first frame came from the body rates.
  CHECK(imu.counters().imu_from_rates + 1 >= imu.counters().imu_used);
  CHECK(imu.counters().imu_from_rates > 0);
  return r;
}

void print_row(const char* what, const Errors& e) {
  std::printf("  %-22s valid %5.1f %%  mean %6.2f  median %6.2f  p95 %6.2f px\n", what,
              100.0 * e.valid_share(), e.mean(), e.quantile(0.5), e.quantile(0.95));
}

}  // namespace

TEST_CASE("Image- and IMU-based camera motion against the simulator's true camera motion",
          "[track][cmc][sim]") {
  const std::vector<Condition> conditions{
      {"wide_river_day_clear", "wide_river_day_clear"},
      {"canal_day_sway", "canal_day_sway"},
      {"lake_day_glare", "lake_day_glare"},
      {"lake_nightfall_overcast", "lake_nightfall_overcast"},
      {"wide_river_fog", "wide_river_fog"},
      {"moat_day_fog", "moat_day_fog"},
      {"dock_night", "dock_night"},
      {"narrow_river_night_rain", "narrow_river_night_rain"},
      {"open water, fog 25 m", "lake_nightfall_overcast",
       [](usvt::sim::Scenario& s) {
         s.world.time_of_day = usvt::sim::TimeOfDay::kDay;
         s.world.weather = usvt::sim::Weather::kFog;
         s.world.fog_visibility_m = 25.0;
       }},
      {"open water, night, unlit", "lake_nightfall_overcast",
       [](usvt::sim::Scenario& s) {
         s.world.time_of_day = usvt::sim::TimeOfDay::kNight;
         s.targets.lit_fraction_at_night = 0.0;
       }},
      {"open water, sway, fog 25 m", "lake_day_droplets",
       [](usvt::sim::Scenario& s) {
         s.world.weather = usvt::sim::Weather::kFog;
         s.world.fog_visibility_m = 25.0;
         s.world.lens_droplets = 0;
       }},
      {"canal_day_sway, 20 of every 50 frames blank", "canal_day_sway", nullptr, 50, 20},
  };
  constexpr std::uint32_t kFrames = 150;  // 5 s at 30 Hz, more than a sway period
  std::vector<double> all_dyaw, all_dpitch, all_droll;
  for (const auto& condition : conditions) {
    const ConditionResult r = run_condition(condition, kFrames);
    std::printf("%s (640x360, %u frames)\n", r.name.c_str(), kFrames);
    print_row("no compensation", r.none);
    print_row("image (valid frames)", r.image_valid);
    print_row("image as used", r.image_used);
    print_row("imu (body rates)", r.imu);
    print_row("imu, attitude change", r.imu_attitude);
    print_row("imu, true attitude", r.imu_true);
    print_row("image_then_imu", r.image_then_imu);
    print_row("gyro, every sample", r.gyro);
    all_dyaw.insert(all_dyaw.end(), r.dyaw_err_deg.begin(), r.dyaw_err_deg.end());
    all_dpitch.insert(all_dpitch.end(), r.dpitch_err_deg.begin(), r.dpitch_err_deg.end());
    all_droll.insert(all_droll.end(), r.droll_err_deg.begin(), r.droll_err_deg.end());

    INFO(r.name);
    // The IMU estimate exists on every frame after the first, whatever the image shows.
    CHECK(r.imu.valid_share() > 0.99);
    // With the true attitude, the homography's affine removes more than half the motion (p95).
    CHECK(r.imu_true.quantile(0.95) < 0.5 * r.none.quantile(0.95));
    // The estimate from the frames' body rates beats the differenced attitude angles and no compensation,
    // and is as good as integrating every IMU sample between the frames (p95 within 10 %).
    CHECK(r.imu.quantile(0.95) < r.imu_attitude.quantile(0.95));
    CHECK(r.imu.quantile(0.95) < 0.5 * r.none.quantile(0.95));
    CHECK(r.imu.quantile(0.95) < 1.1 * r.gyro.quantile(0.95));
    // The fallback always has an estimate and is never worse at p95 than the worse of its two sources.
    CHECK(r.image_then_imu.valid_share() > 0.99);
    CHECK(r.image_then_imu.quantile(0.95) <=
          std::max(r.image_used.quantile(0.95), r.imu.quantile(0.95)) + 1e-9);
  }
  std::printf(
      "IMU attitude change error per frame (all conditions): rms yaw %.3f, pitch %.3f, roll %.3f deg\n",
      rms(all_dyaw), rms(all_dpitch), rms(all_droll));
  // The simulator's IMU is noisy (0.2 deg yaw, 0.05 deg pitch/roll per sample): the frame-to-frame change
  // carries that noise.
  CHECK(rms(all_dyaw) > 0.05);
  CHECK(rms(all_droll) < rms(all_dyaw));
}
