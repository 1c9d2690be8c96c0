#pragma once
// Live camera through cv::VideoCapture: a V4L2 device (index "0" or "/dev/video0"), a GStreamer pipeline (any
// string with '!', ending in appsink), an RTSP/HTTP URL, or a video file. Frames are JPEG-encoded at the
// configured quality or passed as packed BGR8. A device that fails to open or stops delivering is released
// and reopened with exponential backoff; each loss is counted. (A video file that ends is "lost" too, so it
// is replayed from the start.) Stamps: receive time (CLOCK_REALTIME) minus the configured latency;
// VideoCapture gives no reliable sensor time.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/ingest/live_sources.hpp"
#include "usvt/types/sensor.hpp"

namespace cv {
class VideoCapture;
}

namespace usvt::ingest {

enum class CameraSourceKind { kIndex, kDevice, kGstreamer, kNetwork, kFile };
CameraSourceKind classify_camera_source(const std::string& source);
const char* to_string(CameraSourceKind kind);

struct LiveCameraConfig {
  std::string source;  // see above
  int width_px = 0;    // requested size/rate; 0: the device's default
  int height_px = 0;
  double fps = 0.0;
  ImageEncoding encoding = ImageEncoding::kJpeg;
  int jpeg_quality = 90;          // 1..100
  std::int64_t latency_ns = 0;    // capture-to-receive latency subtracted from the stamp [ns]
  double reopen_initial_s = 0.5;  // first reopen delay, doubling up to reopen_max_s
  double reopen_max_s = 10.0;
  std::string sequence = "live";
};

[[nodiscard]] Status validate(const LiveCameraConfig& config);

struct LiveCameraCounters {
  std::uint64_t frames = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t lost = 0;     // an open device stopped delivering frames
  std::uint64_t reopens = 0;  // successful opens after the first
  std::uint64_t encode_failures = 0;
  std::uint64_t empty_frames = 0;
};

// (name, value) pairs for the stage's health counters ("camera_lost", ...).
std::vector<std::pair<std::string, std::uint64_t>> health_counters(const LiveCameraCounters& counters);

class LiveCamera final : public CameraSource {
 public:
  explicit LiveCamera(LiveCameraConfig config);
  ~LiveCamera() override;
  LiveCamera(const LiveCamera&) = delete;
  LiveCamera& operator=(const LiveCamera&) = delete;

  // The next frame, or nullopt when no frame is available now: the device is closed and waiting for its
  // reopen time (this waits at most `timeout_ms` for it), or the read failed (then counted and the device
  // released). Never an error for device trouble; kInvalidArgument only for a bad config.
  Expected<std::optional<CameraFrame>> next(int timeout_ms) override;
  // "camera": frames, encode failures + bad frames as errors, reopens, and health_counters().
  [[nodiscard]] SourceHealth health() const override;

  [[nodiscard]] const LiveCameraCounters& counters() const { return counters_; }
  [[nodiscard]] bool is_open() const;

 private:
  bool try_open();

  LiveCameraConfig config_;
  std::unique_ptr<cv::VideoCapture> capture_;
  LiveCameraCounters counters_;
  bool ever_opened_ = false;
  std::int64_t next_open_ns_ = 0;
  double backoff_s_;
  std::uint32_t frame_index_ = 0;
};

}  // namespace usvt::ingest
