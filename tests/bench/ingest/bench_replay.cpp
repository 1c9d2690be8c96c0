// Replay-source throughput at 1920x1080 and the CPU cost of a real-time 30 Hz replay.
//   build-<dir>-rel/tests/bench/ingest/usvt_bench_ingest
// The sequence (300 frames of one 1920x1080 JPEG with texture, a 300-point radar CSV per frame, GPS 10 Hz,
// IMU 50 Hz) is written once to the temp directory; the first pass warms the page cache.

#include <benchmark/benchmark.h>

#include <time.h>

#include <filesystem>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/ingest/replay_clock.hpp"
#include "usvt/ingest/replay_source.hpp"
#include "usvt/ingest/sensor_clock.hpp"

namespace {

constexpr std::uint32_t kFrames = 300;
constexpr double kFrameRateHz = 30.0;
constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000;

struct BenchSequence {
  usvt::dataset::SequencePaths paths;
  std::size_t jpeg_bytes = 0;
};

const BenchSequence& sequence() {
  static const BenchSequence seq = [] {
    const std::string root = (std::filesystem::temp_directory_path() / "usvt_bench_ingest").string();
    std::filesystem::remove_all(root);
    BenchSequence out;
    out.paths = usvt::dataset::SequencePaths::make(root, usvt::dataset::Split::kTest, "bench1080");
    if (!out.paths.create_directories()) std::abort();
    usvt::dataset::SeqInfo info;
    info.name = "bench1080";
    info.frame_rate_hz = kFrameRateHz;
    info.seq_length = kFrames;
    info.im_width_px = 1920;
    info.im_height_px = 1080;
    if (!usvt::dataset::write_seqinfo(out.paths.seqinfo, info)) std::abort();
    // Sky/water gradient with sensor-like noise: about the size of a real camera JPEG at quality 90.
    cv::Mat image(1080, 1920, CV_8UC3);
    for (int y = 0; y < image.rows; ++y) {
      image.row(y).setTo(cv::Scalar(120 + y / 10, 110 + y / 12, 90 + y / 20));
    }
    cv::Mat noise(image.size(), CV_8UC3);
    cv::setRNGSeed(11);
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
    image += noise;
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
    out.jpeg_bytes = jpeg.size();
    const auto period = static_cast<std::int64_t>(1e9 / kFrameRateHz);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> uniform(0.0F, 1.0F);
    for (std::uint32_t f = 1; f <= kFrames; ++f) {
      if (!usvt::dataset::write_file_bytes(out.paths.image_in(info, f), jpeg)) std::abort();
      usvt::RadarScan scan;
      scan.stamp_ns = kStartNs + static_cast<std::int64_t>(f - 1) * period + 5'000'000;
      for (int i = 0; i < 300; ++i) {
        usvt::RadarPoint p;
        p.range_m = 200.0F * uniform(rng);
        p.azimuth_deg = 110.0F * uniform(rng) - 55.0F;
        p.power_db = 20.0F * uniform(rng);
        p.x_m = p.range_m;
        scan.points.push_back(p);
      }
      if (!usvt::dataset::write_radar_csv(out.paths.radar(f), scan)) std::abort();
    }
    std::vector<usvt::GpsFix> gps;
    std::vector<usvt::ImuSample> imu;
    const std::int64_t end = kStartNs + static_cast<std::int64_t>(kFrames) * period;
    for (std::int64_t t = kStartNs; t < end; t += 100'000'000)
      gps.push_back(usvt::GpsFix{t, 31.0, 121.0});
    for (std::int64_t t = kStartNs; t < end; t += 20'000'000) {
      usvt::ImuSample s;
      s.stamp_ns = t;
      imu.push_back(s);
    }
    if (!usvt::dataset::write_gps_csv(out.paths.gps, gps) ||
        !usvt::dataset::write_imu_csv(out.paths.imu, imu)) {
      std::abort();
    }
    return out;
  }();
  return seq;
}

std::int64_t process_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Frames/s of draining the replay source as fast as possible (what lockstep replay can be fed with).
void BM_ReplayThroughput1080p(benchmark::State& state) {
  const BenchSequence& seq = sequence();
  usvt::ingest::ReplayOptions options;
  options.read_ahead = static_cast<std::size_t>(state.range(0));
  std::uint64_t frames = 0;
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    auto source = usvt::ingest::ReplaySource::open(seq.paths, options);
    if (!source) {
      state.SkipWithError(source.status().to_string().c_str());
      return;
    }
    while (auto event = (*source)->next()) {
      if (const auto* frame = std::get_if<usvt::CameraFrame>(&*event)) {
        ++frames;
        bytes += frame->data.size();
      }
      benchmark::DoNotOptimize(*event);
    }
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["MB_per_s"] =
      benchmark::Counter(static_cast<double>(bytes) / 1e6, benchmark::Counter::kIsRate);
  state.counters["jpeg_kB"] = static_cast<double>(seq.jpeg_bytes) / 1e3;
}
BENCHMARK(BM_ReplayThroughput1080p)
    ->Arg(0)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3.0);

// CPU of a real-time replay (rate 1, 30 Hz camera + 30 Hz radar + GPS + IMU) over 3 s: process CPU time
// (all threads) / wall time.
void BM_RealTime30HzCpu(benchmark::State& state) {
  const BenchSequence& seq = sequence();
  usvt::ingest::ReplayOptions options;
  options.duration_s = 3.0;
  double cpu_fraction = 0.0;
  std::uint64_t frames = 0;
  for (auto _ : state) {
    auto source = usvt::ingest::ReplaySource::open(seq.paths, options);
    if (!source) {
      state.SkipWithError(source.status().to_string().c_str());
      return;
    }
    usvt::ingest::ReplayClock clock;
    usvt::ingest::Pacer pacer(clock);
    std::atomic<bool> stop{false};
    const std::int64_t cpu0 = process_cpu_ns();
    const std::int64_t wall0 = usvt::ingest::monotonic_now_ns();
    while (auto event = (*source)->next()) {
      if (!pacer.wait_until_due(usvt::ingest::stamp_of(*event), stop)) break;
      if (std::holds_alternative<usvt::CameraFrame>(*event)) ++frames;
      benchmark::DoNotOptimize(*event);
    }
    cpu_fraction = static_cast<double>(process_cpu_ns() - cpu0) /
                   static_cast<double>(usvt::ingest::monotonic_now_ns() - wall0);
  }
  state.counters["cpu_percent"] = 100.0 * cpu_fraction;
  state.counters["frames"] = static_cast<double>(frames);
}
BENCHMARK(BM_RealTime30HzCpu)->Iterations(1)->Repetitions(3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
