#include "usvt/ingest/live_camera.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "usvt/common/log.hpp"
#include "usvt/ingest/sensor_clock.hpp"

namespace usvt::ingest {

CameraSourceKind classify_camera_source(const std::string& source) {
  if (!source.empty() &&
      std::all_of(source.begin(), source.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return CameraSourceKind::kIndex;
  }
  if (source.find('!') != std::string::npos) return CameraSourceKind::kGstreamer;
  if (source.find("://") != std::string::npos) return CameraSourceKind::kNetwork;
  if (source.rfind("/dev/", 0) == 0) return CameraSourceKind::kDevice;
  return CameraSourceKind::kFile;
}

const char* to_string(CameraSourceKind kind) {
  switch (kind) {
    case CameraSourceKind::kIndex:
      return "v4l2 index";
    case CameraSourceKind::kDevice:
      return "v4l2 device";
    case CameraSourceKind::kGstreamer:
      return "gstreamer pipeline";
    case CameraSourceKind::kNetwork:
      return "network stream";
    case CameraSourceKind::kFile:
      return "video file";
  }
  return "?";
}

Status validate(const LiveCameraConfig& config) {
  if (config.source.empty()) return error(StatusCode::kInvalidArgument, "camera.source is empty");
  if (config.jpeg_quality < 1 || config.jpeg_quality > 100) {
    return error(StatusCode::kInvalidArgument, "camera.jpeg_quality must be in 1..100");
  }
  if (config.width_px < 0 || config.height_px < 0 || config.fps < 0.0) {
    return error(StatusCode::kInvalidArgument, "camera width/height/fps must be >= 0");
  }
  if (!(config.reopen_initial_s > 0.0) || config.reopen_max_s < config.reopen_initial_s) {
    return error(StatusCode::kInvalidArgument,
                 "camera reopen delays: need 0 < reopen_initial_s <= reopen_max_s");
  }
  return Status::ok();
}

std::vector<std::pair<std::string, std::uint64_t>> health_counters(const LiveCameraCounters& c) {
  return {{"camera_frames", c.frames},
          {"camera_open_failures", c.open_failures},
          {"camera_lost", c.lost},
          {"camera_reopens", c.reopens},
          {"camera_encode_failures", c.encode_failures},
          {"camera_bad_frames", c.empty_frames}};
}

LiveCamera::LiveCamera(LiveCameraConfig config)
    : config_(std::move(config)),
      capture_(std::make_unique<cv::VideoCapture>()),
      backoff_s_(config_.reopen_initial_s) {}

LiveCamera::~LiveCamera() = default;

SourceHealth LiveCamera::health() const {
  SourceHealth health;
  health.name = "camera";
  health.samples = counters_.frames;
  health.errors = counters_.encode_failures + counters_.empty_frames;
  health.reconnects = counters_.reopens;
  health.counters = health_counters(counters_);
  return health;
}

bool LiveCamera::is_open() const {
  return capture_->isOpened();
}

bool LiveCamera::try_open() {
  const CameraSourceKind kind = classify_camera_source(config_.source);
  bool opened = false;
  try {
    switch (kind) {
      case CameraSourceKind::kIndex:
        opened = capture_->open(std::stoi(config_.source), cv::CAP_V4L2);
        break;
      case CameraSourceKind::kDevice:
        opened = capture_->open(config_.source, cv::CAP_V4L2);
        break;
      case CameraSourceKind::kGstreamer:
        opened = capture_->open(config_.source, cv::CAP_GSTREAMER);
        break;
      case CameraSourceKind::kNetwork:
      case CameraSourceKind::kFile:
        // FFmpeg first (files, RTSP), then any backend that takes the string.
        opened =
            capture_->open(config_.source, cv::CAP_FFMPEG) || capture_->open(config_.source, cv::CAP_ANY);
        break;
    }
  } catch (const std::exception& e) {
    usvt::log::get().warn("camera {}: open threw: {}", config_.source, e.what());
    opened = false;
  }
  if (!opened) {
    ++counters_.open_failures;
    usvt::log::get().warn("camera: cannot open {} '{}' (retry in {:.2f} s)", to_string(kind), config_.source,
                          backoff_s_);
    next_open_ns_ = monotonic_now_ns() + static_cast<std::int64_t>(backoff_s_ * 1e9);
    backoff_s_ = std::min(backoff_s_ * 2.0, config_.reopen_max_s);
    return false;
  }
  if (kind == CameraSourceKind::kIndex || kind == CameraSourceKind::kDevice) {
    if (config_.width_px > 0) capture_->set(cv::CAP_PROP_FRAME_WIDTH, config_.width_px);
    if (config_.height_px > 0) capture_->set(cv::CAP_PROP_FRAME_HEIGHT, config_.height_px);
    if (config_.fps > 0.0) capture_->set(cv::CAP_PROP_FPS, config_.fps);
  }
  if (ever_opened_) ++counters_.reopens;
  ever_opened_ = true;
  backoff_s_ = config_.reopen_initial_s;
  usvt::log::get().info("camera: opened {} '{}' ({}x{})", to_string(kind), config_.source,
                        capture_->get(cv::CAP_PROP_FRAME_WIDTH), capture_->get(cv::CAP_PROP_FRAME_HEIGHT));
  return true;
}

Expected<std::optional<CameraFrame>> LiveCamera::next(int timeout_ms) {
  USVT_RETURN_IF_ERROR(validate(config_));
  if (!capture_->isOpened()) {
    const std::int64_t now = monotonic_now_ns();
    if (now < next_open_ns_) {
      const std::int64_t wait =
          std::min<std::int64_t>(next_open_ns_ - now, std::max(timeout_ms, 0) * 1'000'000LL);
      std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
      if (monotonic_now_ns() < next_open_ns_) return std::optional<CameraFrame>();
    }
    if (!try_open()) return std::optional<CameraFrame>();
  }
  cv::Mat image;
  bool ok = false;
  try {
    ok = capture_->read(image);
  } catch (const std::exception& e) {
    usvt::log::get().warn("camera {}: read threw: {}", config_.source, e.what());
  }
  const std::int64_t receive_ns = realtime_now_ns();
  if (!ok || image.empty()) {
    ++counters_.lost;
    usvt::log::get().warn("camera: '{}' delivered no frame; releasing and reopening in {:.2f} s",
                          config_.source, backoff_s_);
    capture_->release();
    next_open_ns_ = monotonic_now_ns() + static_cast<std::int64_t>(backoff_s_ * 1e9);
    return std::optional<CameraFrame>();
  }
  if (image.type() != CV_8UC3) {
    ++counters_.empty_frames;
    usvt::log::get().warn("camera: '{}' delivered a frame of type {} (want 8-bit BGR): skipped",
                          config_.source, image.type());
    return std::optional<CameraFrame>();
  }
  CameraFrame frame;
  frame.sequence = config_.sequence;
  frame.frame = ++frame_index_;
  frame.stamp_ns = receive_ns - config_.latency_ns;
  frame.width_px = static_cast<std::uint32_t>(image.cols);
  frame.height_px = static_cast<std::uint32_t>(image.rows);
  frame.encoding = config_.encoding;
  if (config_.encoding == ImageEncoding::kJpeg) {
    const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, config_.jpeg_quality};
    if (!cv::imencode(".jpg", image, frame.data, params)) {
      ++counters_.encode_failures;
      usvt::log::get().warn("camera: JPEG encoding failed: frame skipped");
      return std::optional<CameraFrame>();
    }
  } else {
    if (!image.isContinuous()) image = image.clone();
    frame.data.assign(image.data, image.data + image.total() * image.elemSize());
  }
  ++counters_.frames;
  return std::optional<CameraFrame>(std::move(frame));
}

}  // namespace usvt::ingest
