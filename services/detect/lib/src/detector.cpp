#include "usvt/detect/detector.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "backend.hpp"
#include "classic_backend.hpp"
#ifdef USVT_DETECT_HAVE_DATASET
#include "file_backend.hpp"
#endif
#include "onnx_backend.hpp"
#include "usvt/detect/motion.hpp"

namespace usvt::detect {

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

class PipelineDetector final : public Detector {
 public:
  PipelineDetector(const DetectorConfig& config, std::unique_ptr<DetectorBackend> backend)
      : config_(config), backend_(std::move(backend)) {
    if (config.motion.enabled) motion_.emplace(config.motion);
  }

  Expected<FrameDetections> detect(const CameraFrame& frame) override {
    ++health_.frames_in;
    FrameDetections out;
    out.sequence = frame.sequence;
    out.frame = frame.frame;
    out.stamp_ns = frame.stamp_ns;
    if (motion_ && frame.sequence != last_sequence_) motion_->reset();
    last_sequence_ = frame.sequence;

    int reduction =
        backend_->decode_reduction(static_cast<int>(frame.width_px), static_cast<int>(frame.height_px));
    // Motion needs pixels even when the backend does not; a 1/4 decode is plenty for flow. Then bad pixels
    // only cost the motion estimate, not the frame.
    const bool pixels_optional = reduction == 0;
    if (pixels_optional && motion_) reduction = 4;
    DecodedImage image;
    if (reduction > 0) {
      bool decode_failure = false;
      const auto decode_start = std::chrono::steady_clock::now();
      auto decoded = decode_frame(frame, reduction, decode_failure);
      health_.decode_ms += ms_since(decode_start);
      if (decoded) {
        image = std::move(*decoded);
      } else {
        ++(decode_failure ? health_.decode_failures : health_.bad_frames);
        if (motion_) motion_->reset();
        if (!pixels_optional) {
          ++health_.frames_failed;
          return decoded.status();
        }
      }
    }
    const auto backend_start = std::chrono::steady_clock::now();
    auto dets = backend_->run(frame, image);
    health_.backend_ms += ms_since(backend_start);
    if (!dets) {
      ++health_.frames_failed;
      ++health_.inference_failures;
      return dets.status();
    }
    out.detections = std::move(*dets);
    const double low = config_.score_threshold;
    out.detections.erase(std::remove_if(out.detections.begin(), out.detections.end(),
                                        [low](const Detection& d) { return !(d.score >= low); }),
                         out.detections.end());
    std::stable_sort(out.detections.begin(), out.detections.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
    if (static_cast<int>(out.detections.size()) > config_.max_detections) {
      out.detections.resize(static_cast<std::size_t>(config_.max_detections));
    }
    if (motion_ && !image.bgr.empty()) {
      const auto motion_start = std::chrono::steady_clock::now();
      out.motion = motion_->update_bgr(image.bgr.ptr<std::uint8_t>(), image.bgr.cols, image.bgr.rows,
                                       static_cast<int>(image.bgr.step[0]), image.to_full_x);
      health_.motion_ms += ms_since(motion_start);
    }
    ++(out.motion.valid ? health_.motion_valid : health_.motion_invalid);
    ++health_.frames_ok;
    health_.detections_out += out.detections.size();
    return out;
  }

  [[nodiscard]] DetectorHealth health() const override { return health_; }

  [[nodiscard]] std::string timing() const override {
    if (health_.frames_in == 0) return {};
    const double n = static_cast<double>(health_.frames_in);
    const std::string steps = backend_->timing(health_.frames_in);
    char text[256];
    std::snprintf(text, sizeof text, "decode %.2f, backend %.2f%s%s%s, motion %.2f ms/frame (mean of %llu)",
                  health_.decode_ms / n, health_.backend_ms / n, steps.empty() ? "" : " (", steps.c_str(),
                  steps.empty() ? "" : ")", health_.motion_ms / n,
                  static_cast<unsigned long long>(health_.frames_in));
    return text;
  }

  [[nodiscard]] std::string describe() const override {
    return backend_->describe() + ", score >= " + std::to_string(config_.score_threshold) + ", motion " +
           (motion_ ? "on" : "off");
  }

 private:
  DetectorConfig config_;
  std::unique_ptr<DetectorBackend> backend_;
  std::optional<MotionEstimator> motion_;
  std::string last_sequence_;
  DetectorHealth health_;
};

}  // namespace

Expected<std::unique_ptr<Detector>> make_detector(const DetectorConfig& config) {
  Expected<std::unique_ptr<DetectorBackend>> backend = Status(StatusCode::kInternal, "no backend");
  switch (config.backend) {
    case Backend::kOnnx:
      backend = make_onnx_backend(config.onnx, config.score_threshold);
      break;
    case Backend::kClassic:
      backend = make_classic_backend(config.classic);
      break;
    case Backend::kFile:
#ifdef USVT_DETECT_HAVE_DATASET
      backend = make_file_backend(config.file);
#else
      backend = Status(StatusCode::kUnsupported, "file backend: this build has no usvt::dataset MOT reader");
#endif
      break;
  }
  if (!backend) return backend.status();
  return std::unique_ptr<Detector>(std::make_unique<PipelineDetector>(config, std::move(*backend)));
}

}  // namespace usvt::detect
