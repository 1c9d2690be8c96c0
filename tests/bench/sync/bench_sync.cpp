// Per-frame cost of the synchronizer with a 5,000-point radar scan: the whole lockstep step (push camera and
// scan, poll: pairing, pose, copy, non-finite filter, doppler compensation, projection with distortion), and
// the point work alone.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "usvt/geometry/camera_model.hpp"
#include "usvt/sync/radar_points.hpp"
#include "usvt/sync/synchronizer.hpp"

namespace {

constexpr std::int64_t kMs = 1'000'000;

usvt::Calibration bench_calibration() {
  usvt::Calibration c;
  c.source = "bench";
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  c.camera_matrix = {1000.0, 0.0, 960.0, 0.0, 1000.0, 540.0, 0.0, 0.0, 1.0};
  c.distortion = {-0.12, 0.03, 0.001, -0.001, 0.0};
  c.radar_to_camera = {0.0, -1.0, 0.0, 0.05, 0.0, 0.0, -1.0, 0.3, 1.0, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0, 1.0};
  return c;
}

std::vector<usvt::RadarPoint> scan_points(std::size_t count) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> range(2.0F, 200.0F), azimuth(-0.96F, 0.96F), elevation(-0.39F, 0.39F);
  std::uniform_real_distribution<float> doppler(-5.0F, 5.0F);
  std::vector<usvt::RadarPoint> points(count);
  for (auto& p : points) {
    const float r = range(rng), az = azimuth(rng), el = elevation(rng);
    p.range_m = r;
    p.x_m = r * std::cos(el) * std::cos(az);
    p.y_m = r * std::cos(el) * std::sin(az);
    p.z_m = r * std::sin(el);
    p.doppler_mps = doppler(rng);
  }
  return points;
}

void BM_SyncFrame5000(benchmark::State& state) {
  const auto points = scan_points(static_cast<std::size_t>(state.range(0)));
  usvt::sync::Synchronizer sync(usvt::sync::SyncConfig{});
  if (!sync.set_calibration(bench_calibration()).is_ok()) state.SkipWithError("calibration");
  sync.set_expected_streams(true, true, true);
  std::int64_t t = 1000 * kMs;
  std::uint32_t frame = 1;
  // Pose samples around every frame so the pose is interpolated, not extrapolated.
  auto push_pose = [&](std::int64_t stamp) {
    usvt::GpsFix fix;
    fix.stamp_ns = stamp;
    fix.latitude_deg = 30.0 + 1e-7 * static_cast<double>(frame);
    fix.longitude_deg = 120.0;
    fix.ground_speed_mps = 2.0;
    sync.push_gps(fix);
    usvt::ImuSample imu;
    imu.stamp_ns = stamp;
    imu.yaw_deg = static_cast<double>(frame % 360);
    sync.push_imu(imu);
  };
  push_pose(t - 20 * kMs);
  usvt::RadarScan scan;
  scan.sequence = "bench";
  for (auto _ : state) {
    scan.frame = frame;
    scan.stamp_ns = t;
    scan.points = points;  // the copy a DDS take would hand over
    sync.push_radar(std::move(scan));
    usvt::sync::CameraFrameMeta meta;
    meta.sequence = "bench";
    meta.frame = frame;
    meta.stamp_ns = t;
    sync.push_camera(meta);
    push_pose(t + 20 * kMs);
    // A later scan closes the decision.
    usvt::RadarScan closing;
    closing.stamp_ns = t + 66 * kMs;
    closing.frame = frame + 1;
    sync.push_radar(std::move(closing));
    auto frames = sync.poll(0, true);
    if (frames.size() != 1 || frames[0].points.size() != points.size())
      state.SkipWithError("unexpected output");
    benchmark::DoNotOptimize(frames.data());
    t += 100 * kMs;
    ++frame;
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SyncFrame5000)->Arg(5000)->Unit(benchmark::kMicrosecond);

void BM_PreparePoints(benchmark::State& state) {
  const auto points = scan_points(static_cast<std::size_t>(state.range(0)));
  auto camera = usvt::geometry::CameraModel::from_calibration(bench_calibration());
  if (!camera) state.SkipWithError("calibration");
  const Eigen::Vector3d ego(2.0, 0.1, 0.0);
  std::vector<usvt::RadarPoint> work;
  for (auto _ : state) {
    work = points;
    auto stats = usvt::sync::prepare_radar_points(work, &ego, &*camera);
    benchmark::DoNotOptimize(stats);
    benchmark::DoNotOptimize(work.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_PreparePoints)->Arg(5000)->Unit(benchmark::kMicrosecond);

void BM_ProjectOnly(benchmark::State& state) {
  auto points = scan_points(static_cast<std::size_t>(state.range(0)));
  auto camera = usvt::geometry::CameraModel::from_calibration(bench_calibration());
  if (!camera) state.SkipWithError("calibration");
  for (auto _ : state) {
    camera->project_points(points);
    benchmark::DoNotOptimize(points.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ProjectOnly)->Arg(5000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
