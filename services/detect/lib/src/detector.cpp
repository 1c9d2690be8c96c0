#include "usvt/detect/detector.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <future>
#include <optional>
#include <thread>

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

  Expected<FrameDetections> detect(const CameraFrame& frame) override { return finish(frame, decode(frame)); }

  void detect_each(const std::vector<CameraFrame>& frames, const FrameDone& done) override {
    if (frames.empty()) return;
    const bool pixels = motion_ || backend_->decode_reduction(static_cast<int>(frames[0].width_px),
                                                              static_cast<int>(frames[0].height_px)) > 0;
    if (frames.size() < 2 || !pixels) {
      Detector::detect_each(frames, done);
      return;
    }
    std::vector<std::promise<Decoded>> ahead(frames.size());
    std::vector<std::future<Decoded>> ready;
    ready.reserve(frames.size());
    for (auto& promise : ahead)
      ready.push_back(promise.get_future());
    std::thread decoder([&] {
      for (std::size_t i = 1; i < frames.size(); ++i) {
        try {
          ahead[i].set_value(decode(frames[i]));
        } catch (...) {
          ahead[i].set_exception(std::current_exception());
        }
      }
    });
    struct Join {
      std::thread& thread;
      ~Join() { thread.join(); }
    } join{decoder};
    done(0, finish(frames[0], decode(frames[0])));
    for (std::size_t i = 1; i < frames.size(); ++i)
      done(i, finish(frames[i], ready[i].get()));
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
  // A frame's pixels as decode_frame gave them, or why not; made on any thread (touches no member but the
  // backend's const decode_reduction), consumed in frame order by finish().
  struct Decoded {
    int reduction = 0;  // 0: no pixels asked for
    bool pixels_optional = false;
    Expected<DecodedImage> image = DecodedImage{};
    bool decode_failure = false;
    double ms = 0.0;
  };

  Decoded decode(const CameraFrame& frame) const {
    Decoded d;
    d.reduction =
        backend_->decode_reduction(static_cast<int>(frame.width_px), static_cast<int>(frame.height_px));
    // Motion needs pixels even when the backend does not; a grey 1/4 decode is plenty for flow. Then bad
    // pixels only cost the motion estimate, not the frame.
    d.pixels_optional = d.reduction == 0;
    if (d.pixels_optional && motion_) d.reduction = 4;
    if (d.reduction == 0) return d;
    const DecodeColour colour = d.pixels_optional ? DecodeColour::kGrey : DecodeColour::kBgr;
    const auto start = std::chrono::steady_clock::now();
    d.image = decode_frame(frame, d.reduction, colour, d.decode_failure);
    d.ms = ms_since(start);
    return d;
  }

  Expected<FrameDetections> finish(const CameraFrame& frame, Decoded decoded) {
    ++health_.frames_in;
    FrameDetections out;
    out.sequence = frame.sequence;
    out.frame = frame.frame;
    out.stamp_ns = frame.stamp_ns;
    if (motion_ && frame.sequence != last_sequence_) motion_->reset();
    last_sequence_ = frame.sequence;

    DecodedImage image;
    if (decoded.reduction > 0) {
      health_.decode_ms += decoded.ms;
      if (decoded.image) {
        image = std::move(*decoded.image);
      } else {
        ++(decoded.decode_failure ? health_.decode_failures : health_.bad_frames);
        if (motion_) motion_->reset();
        if (!decoded.pixels_optional) {
          ++health_.frames_failed;
          return decoded.image.status();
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
    if (motion_ && !(image.bgr.empty() && image.grey.empty())) {
      const auto motion_start = std::chrono::steady_clock::now();
      const cv::Mat& px = image.grey.empty() ? image.bgr : image.grey;
      out.motion = image.grey.empty() ? motion_->update_bgr(px.ptr<std::uint8_t>(), px.cols, px.rows,
                                                            static_cast<int>(px.step[0]), image.to_full_x)
                                      : motion_->update(px.ptr<std::uint8_t>(), px.cols, px.rows,
                                                        static_cast<int>(px.step[0]), image.to_full_x);
      health_.motion_ms += ms_since(motion_start);
    }
    ++(out.motion.valid ? health_.motion_valid : health_.motion_invalid);
    ++health_.frames_ok;
    health_.detections_out += out.detections.size();
    return out;
  }

  DetectorConfig config_;
  std::unique_ptr<DetectorBackend> backend_;
  std::optional<MotionEstimator> motion_;
  std::string last_sequence_;
  DetectorHealth health_;
};

}  // namespace

void Detector::detect_each(const std::vector<CameraFrame>& frames, const FrameDone& done) {
  for (std::size_t i = 0; i < frames.size(); ++i)
    done(i, detect(frames[i]));
}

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
