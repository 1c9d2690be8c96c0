// Per-frame latency of each detect backend on a 1920x1080 JPEG frame, JPEG decode included. Each benchmark
// reports the per-frame median and p99 (counters p50_ms, p99_ms) over its iterations.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../../unit/detect/scene.hpp"
#include "usvt/common/jpeg_header.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/detect/motion.hpp"

namespace {

const usvt::CameraFrame& scene_frame() {
  static const usvt::CameraFrame frame = [] {
    using usvt::detect::test::Hull;
    const std::vector<Hull> hulls{{cv::Rect(600, 395, 180, 40), cv::Rect(640, 365, 80, 30)},
                                  {cv::Rect(1400, 700, 90, 30), cv::Rect()},
                                  {cv::Rect(200, 420, 60, 20), cv::Rect(215, 405, 20, 15)}};
    return usvt::detect::test::jpeg_frame(usvt::detect::test::water_scene(1920, 1080, 400, hulls, 5), 1);
  }();
  return frame;
}

void record(benchmark::State& state, std::vector<double>& ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * ms.size()))];
}

void run_detector(benchmark::State& state, const usvt::detect::DetectorConfig& cfg,
                  const usvt::CameraFrame& frame) {
  auto detector = usvt::detect::make_detector(cfg);
  if (!detector) {
    state.SkipWithError(detector.status().to_string().c_str());
    return;
  }
  std::vector<double> ms;
  std::size_t dets = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto result = (*detector)->detect(frame);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (!result) {
      state.SkipWithError(result.status().to_string().c_str());
      return;
    }
    dets += result->detections.size();
    benchmark::DoNotOptimize(result);
  }
  record(state, ms);
  state.counters["dets_per_frame"] = static_cast<double>(dets) / static_cast<double>(ms.size());
}

usvt::detect::DetectorConfig base(usvt::detect::Backend backend, bool motion) {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = backend;
  cfg.motion.enabled = motion;
  return cfg;
}

void BM_Classic1080pJpeg(benchmark::State& state) {
  cv::setNumThreads(1);
  run_detector(state, base(usvt::detect::Backend::kClassic, false), scene_frame());
}
BENCHMARK(BM_Classic1080pJpeg)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_Classic1080pJpegWithMotion(benchmark::State& state) {
  cv::setNumThreads(1);
  run_detector(state, base(usvt::detect::Backend::kClassic, true), scene_frame());
}
BENCHMARK(BM_Classic1080pJpegWithMotion)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// A real JPEG (e.g. a simulator frame) named by USVT_DETECT_BENCH_JPEG, as a frame; false (and the benchmark
// skipped) when unset or unreadable.
bool frame_from_env(benchmark::State& state, usvt::CameraFrame& frame) {
  const char* path = std::getenv("USVT_DETECT_BENCH_JPEG");
  if (path == nullptr) {
    state.SkipWithError("USVT_DETECT_BENCH_JPEG not set");
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  const auto header = usvt::check_jpeg(bytes.data(), bytes.size());
  if (!header) {
    state.SkipWithError("USVT_DETECT_BENCH_JPEG is not a readable JPEG");
    return false;
  }
  frame.sequence = "bench";
  frame.frame = 1;
  frame.encoding = usvt::ImageEncoding::kJpeg;
  frame.width_px = header->width_px;
  frame.height_px = header->height_px;
  frame.data = bytes;
  return true;
}

// Argument: classic.water_step_baseline_frac x 1000 (0: the ramp rule against the neighbour only).
void BM_ClassicJpegFromEnv(benchmark::State& state) {
  usvt::CameraFrame frame;
  if (!frame_from_env(state, frame)) return;
  cv::setNumThreads(1);
  auto cfg = base(usvt::detect::Backend::kClassic, false);
  cfg.classic.water_step_baseline_frac = static_cast<double>(state.range(0)) / 1000.0;
  run_detector(state, cfg, frame);
}
BENCHMARK(BM_ClassicJpegFromEnv)
    ->ArgName("baseline_permille")
    ->Arg(0)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// Argument: 0 the defaults chosen on one suite (closing 11 px, no shoreline band), 1 the current defaults.
void BM_ClassicJpegFromEnvDefaults(benchmark::State& state) {
  usvt::CameraFrame frame;
  if (!frame_from_env(state, frame)) return;
  cv::setNumThreads(1);
  auto cfg = base(usvt::detect::Backend::kClassic, false);
  if (state.range(0) == 0) {
    cfg.classic.close_kernel_px = 11;
    cfg.classic.shore_band_px = 0;
  }
  run_detector(state, cfg, frame);
}
BENCHMARK(BM_ClassicJpegFromEnvDefaults)
    ->ArgName("current")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// Argument: OpenCV worker threads (cv::setNumThreads), 1 or 2 on this machine.
void BM_OnnxTiny1080pJpeg(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  auto cfg = base(usvt::detect::Backend::kOnnx, false);
  cfg.onnx.model_path = std::string(USVT_DETECT_BENCH_MODEL_DIR) + "/tiny_v8.onnx";
  cfg.onnx.input_width = 64;
  cfg.onnx.input_height = 64;
  cfg.onnx.class_map = {0, 1, 2, -1};
  run_detector(state, cfg, scene_frame());
}
BENCHMARK(BM_OnnxTiny1080pJpeg)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// YOLOv8n architecture (3.15 M parameters, 8.7 GFLOPs at 640) with random weights, 80 COCO classes.
void BM_OnnxYolov8nRandom640_1080pJpeg(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  auto cfg = base(usvt::detect::Backend::kOnnx, false);
  cfg.onnx.model_path = std::string(USVT_DETECT_BENCH_MODEL_DIR) + "/yolov8n_random.onnx";
  std::vector<int> coco(80, -1);
  coco[8] = 1;  // COCO "boat"
  cfg.onnx.class_map = coco;
  run_detector(state, cfg, scene_frame());
}
BENCHMARK(BM_OnnxYolov8nRandom640_1080pJpeg)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(10.0);

void BM_File1080p(benchmark::State& state) {
  const std::string path = std::string(USVT_DETECT_BENCH_MODEL_DIR) + "/bench_det.txt";
  {
    std::ofstream out(path);
    for (int f = 1; f <= 1000; ++f) {
      for (int k = 0; k < 10; ++k)
        out << f << ",-1," << 100 * k << ",500,80,40,0." << (k + 1) % 10 << ",-1,-1,-1\n";
    }
  }
  auto cfg = base(usvt::detect::Backend::kFile, false);
  cfg.file.det_path = path;
  usvt::CameraFrame frame = scene_frame();
  frame.frame = 500;
  run_detector(state, cfg, frame);
}
BENCHMARK(BM_File1080p)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
