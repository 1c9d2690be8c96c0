// Time per frame of each tracker on a synthetic scene of N moving objects (fixed seed): 90 % detected per
// frame, 20 % of those with a low score, a few clutter boxes, and one radar cluster per detected object
// (undetected objects have none, so fusion's coasting queries find no cluster: its search is timed in full),
// and an ego pose, so that fusion's world-frame filter and radar revival run as on the boat.
// The scene area grows with N so the density (and thus the size of the gated assignment problems) stays that
// of a busy harbour.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "usvt/track/tracker.hpp"

namespace {

using usvt::track::FrameInput;
using usvt::track::TrackerKind;

constexpr int kFrames = 240;

std::vector<FrameInput> make_scene(int objects, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double scale = std::sqrt(std::max(1.0, objects / 20.0));
  const double width = 1920.0 * scale;
  const double height = 1080.0 * scale;
  struct Obj {
    double x, y, vx, vy, w, h, score, range;
  };
  std::vector<Obj> objs(static_cast<std::size_t>(objects));
  for (auto& o : objs) {
    o = {unit(rng) * width,    unit(rng) * height,  noise(rng) * 3.0,       noise(rng) * 1.0,
         40 + unit(rng) * 160, 20 + unit(rng) * 80, 0.3 + unit(rng) * 0.65, 20 + unit(rng) * 180};
  }
  std::vector<FrameInput> frames(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    FrameInput& in = frames[static_cast<std::size_t>(f)];
    in.frame = static_cast<std::uint32_t>(f + 1);
    in.radar_available = true;
    // The ego pose (at rest, heading east): fusion's world filter runs in ENU, so radar revival is timed too.
    in.ego.position_valid = in.ego.attitude_valid = true;
    in.ego.yaw_deg = 90.0;
    for (auto& o : objs) {
      o.x += o.vx;
      o.y += o.vy;
      if (o.x < 0 || o.x > width) o.vx = -o.vx;
      if (o.y < 0 || o.y > height) o.vy = -o.vy;
      if (unit(rng) < 0.1) continue;
      usvt::Detection d;
      d.box = {o.x + noise(rng), o.y + noise(rng), o.w * (1 + 0.02 * noise(rng)),
               o.h * (1 + 0.02 * noise(rng))};
      d.score = std::min(0.99, std::max(0.11, o.score + 0.1 * noise(rng)));
      in.detections.push_back(d);
      usvt::RadarCluster c;
      c.image_box = {d.box.left + 0.2 * d.box.width, d.box.top + 0.3 * d.box.height, 0.6 * d.box.width,
                     0.4 * d.box.height};
      c.velocity_x_mps = o.vx * 0.5 + 0.1 * noise(rng);
      c.velocity_y_mps = o.vy * 0.5 + 0.1 * noise(rng);
      c.velocity_cov = {0.05, 0.0, 0.05};
      c.point_count = 20;
      c.range_m = o.range;
      // Bearing from the image column (a 90 degree field of view), so the world positions spread as the
      // boxes.
      const double azimuth = (o.x / width - 0.5) * 1.5708;
      c.centroid_x_m = o.range * std::cos(azimuth);
      c.centroid_y_m = -o.range * std::sin(azimuth);
      c.flags = usvt::kClusterVelocityValid | usvt::kClusterImageBoxValid;
      in.clusters.push_back(c);
    }
    const int clutter = objects / 10;
    for (int k = 0; k < clutter; ++k) {
      usvt::Detection d;
      d.box = {unit(rng) * width, unit(rng) * height, 20 + unit(rng) * 60, 10 + unit(rng) * 40};
      d.score = 0.11 + unit(rng) * 0.5;
      in.detections.push_back(d);
    }
  }
  return frames;
}

enum class Radar { kOff, kRcm, kFusion };

void run(benchmark::State& state, TrackerKind kind, Radar radar) {
  const int objects = static_cast<int>(state.range(0));
  const std::vector<FrameInput> frames = make_scene(objects, 42);
  usvt::track::TrackerConfig config = usvt::track::make_preset(kind, usvt::track::Preset::kUsvtrack);
  config.per_class = false;
  config.rcm.enabled = radar != Radar::kOff;
  config.fusion.enabled = radar == Radar::kFusion;
  auto make = [&config]() { return usvt::track::make_tracker(config).value(); };
  auto tracker = make();
  // Warm up into the steady state (tracks confirmed, lost lists filled).
  constexpr std::size_t kWarmup = 60;
  for (std::size_t f = 0; f < kWarmup; ++f)
    tracker->update(frames[f]);
  std::size_t next = kWarmup;
  std::size_t outputs = 0;
  for (auto _ : state) {
    if (next == frames.size()) {
      state.PauseTiming();
      tracker = make();
      for (std::size_t f = 0; f < kWarmup; ++f)
        tracker->update(frames[f]);
      next = kWarmup;
      state.ResumeTiming();
    }
    auto out = tracker->update(frames[next++]);
    outputs += out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["tracks_out"] =
      benchmark::Counter(static_cast<double>(outputs), benchmark::Counter::kAvgIterations);
}

void bytetrack(benchmark::State& s) {
  run(s, TrackerKind::kByteTrack, Radar::kOff);
}
void bytetrack_rcm(benchmark::State& s) {
  run(s, TrackerKind::kByteTrack, Radar::kRcm);
}
void bytetrack_fusion(benchmark::State& s) {
  run(s, TrackerKind::kByteTrack, Radar::kFusion);
}
void ocsort(benchmark::State& s) {
  run(s, TrackerKind::kOcSort, Radar::kOff);
}
void ocsort_rcm(benchmark::State& s) {
  run(s, TrackerKind::kOcSort, Radar::kRcm);
}
void ocsort_fusion(benchmark::State& s) {
  run(s, TrackerKind::kOcSort, Radar::kFusion);
}
void botsort(benchmark::State& s) {
  run(s, TrackerKind::kBotSort, Radar::kOff);
}
void botsort_rcm(benchmark::State& s) {
  run(s, TrackerKind::kBotSort, Radar::kRcm);
}
void botsort_fusion(benchmark::State& s) {
  run(s, TrackerKind::kBotSort, Radar::kFusion);
}
void hybridsort(benchmark::State& s) {
  run(s, TrackerKind::kHybridSort, Radar::kOff);
}
void hybridsort_rcm(benchmark::State& s) {
  run(s, TrackerKind::kHybridSort, Radar::kRcm);
}
void hybridsort_fusion(benchmark::State& s) {
  run(s, TrackerKind::kHybridSort, Radar::kFusion);
}

}  // namespace

#define USVT_TRACK_BENCH(fn) \
  BENCHMARK(fn)->Arg(10)->Arg(20)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond)
USVT_TRACK_BENCH(bytetrack);
USVT_TRACK_BENCH(bytetrack_rcm);
USVT_TRACK_BENCH(bytetrack_fusion);
USVT_TRACK_BENCH(ocsort);
USVT_TRACK_BENCH(ocsort_rcm);
USVT_TRACK_BENCH(ocsort_fusion);
USVT_TRACK_BENCH(botsort);
USVT_TRACK_BENCH(botsort_rcm);
USVT_TRACK_BENCH(botsort_fusion);
USVT_TRACK_BENCH(hybridsort);
USVT_TRACK_BENCH(hybridsort_rcm);
USVT_TRACK_BENCH(hybridsort_fusion);

BENCHMARK_MAIN();
