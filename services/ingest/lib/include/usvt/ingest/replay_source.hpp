#pragma once
// Replay of one dataset sequence (USVTrack layout, read through usvt::dataset) as one time-ordered stream of
// sensor samples, then an end-of-sequence marker.
//
// Order: by sensor stamp; equal stamps in the fixed order camera, radar, GPS, IMU; the same on every run.
// Each stream is taken in file order (camera and radar by frame index, GPS/IMU by row); a sample whose stamp
// is earlier than the previous one of its stream is skipped and counted (out_of_order), so the merged stream
// never goes back. Stamps: camera from img1/timestamps.csv, else derived from frameRate and a start time (the
// first radar scan's stamp moved back to frame 1, else the first GPS/IMU stamp, else 0); radar from its CSV
// (first row), or the camera stamp of its frame when the file has none; GPS/IMU from their CSVs. Window:
// samples with stamp in [t0 + start_offset, t0 + start_offset + duration), t0 the earliest stamp of the
// sequence. Camera frames outside are not read.
// Looping: pass k (0-based) adds k * period to every stamp, period = (last stamp of pass 0 - window start) +
// one camera frame period, so stamps keep increasing across passes and downstream never sees time go
// backwards. Camera/radar frame indices repeat per pass. An EndOfSequence follows every pass (final = true
// after the last). Files are read lazily on a reader thread, at most `read_ahead` samples ahead. Bad input
// never stops the replay: a missing or unreadable file, a truncated/corrupt JPEG (SOI/EOI/SOF check), a
// corrupt CSV row is logged with file (and line), counted, and skipped. With camera_pixels off no image is
// read: camera frames come from seqinfo.ini and the camera stamps alone.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::ingest {

struct EndOfSequence {
  std::string sequence;
  std::uint32_t pass = 0;        // 0-based
  bool final = true;             // no pass follows
  std::uint32_t last_frame = 0;  // highest camera frame index published in this pass
  std::uint64_t camera_frames = 0;
  std::uint64_t radar_scans = 0;
  std::uint64_t gps_fixes = 0;
  std::uint64_t imu_samples = 0;
  std::int64_t stamp_ns = 0;  // stamp of the pass's last sample
};

using SensorSample = std::variant<CameraFrame, RadarScan, GpsFix, ImuSample>;
// Index = the tie-break order (camera, radar, GPS, IMU), then the marker.
using ReplayEvent = std::variant<CameraFrame, RadarScan, GpsFix, ImuSample, EndOfSequence>;

std::int64_t stamp_of(const ReplayEvent& event);
const char* kind_name(const ReplayEvent& event);  // "camera", "radar", "gps", "imu", "end"

struct ReplayStreams {
  bool camera = true;
  bool radar = true;
  bool gps = true;
  bool imu = true;
};

struct ReplayOptions {
  ReplayStreams streams;
  double start_offset_s = 0.0;  // >= 0, from the earliest stamp
  double duration_s = 0.0;      // 0: to the end
  std::uint32_t passes = 1;     // 0: loop forever
  std::size_t read_ahead = 8;   // samples queued ahead by the reader thread; 0: read in next() (no thread)
  bool verify_jpeg = true;      // SOI/EOI/SOF check of camera files
  // false: camera frames are published without reading their images (data empty, size from seqinfo.ini),
  // for consumers that need no pixels (the file detector without image camera motion).
  bool camera_pixels = true;
};

[[nodiscard]] Status validate(const ReplayOptions& options);

// Counters of what was published and what was skipped. Read with ReplaySource::counters() at any time.
struct ReplayCounters {
  std::uint64_t camera_frames = 0;
  std::uint64_t radar_scans = 0;
  std::uint64_t gps_fixes = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t bytes_read = 0;
  std::uint64_t missing_files = 0;   // camera image or radar CSV listed but not readable
  std::uint64_t corrupt_images = 0;  // failed the JPEG check
  std::uint64_t bad_files = 0;       // CSV that could not be parsed at all (no header, missing column)
  std::uint64_t bad_rows = 0;        // CSV rows skipped
  std::uint64_t out_of_order = 0;
  std::uint64_t passes = 0;  // passes finished
};

// (name, value) pairs for the stage's health counters ("replay_missing_files", ...).
std::vector<std::pair<std::string, std::uint64_t>> health_counters(const ReplayCounters& counters);

// What the sequence holds (known after open, before any file of the window is read).
struct ReplayPlan {
  dataset::SequencePaths paths;
  dataset::SeqInfo info;
  std::uint64_t camera_frames = 0;  // in the window, per pass
  std::uint64_t radar_files = 0;    // radar CSVs (whole sequence)
  std::uint64_t gps_fixes = 0;      // rows read (whole sequence)
  std::uint64_t imu_samples = 0;
  std::int64_t first_stamp_ns = 0;  // t0
  std::int64_t window_start_ns = 0;
  std::int64_t window_end_ns = 0;  // exclusive; INT64_MAX when open
  std::int64_t frame_period_ns = 0;
};

class ReplaySource {
 public:
  // Opens a sequence: reads seqinfo.ini, camera stamps, the radar file list and the GPS/IMU CSVs. Absent
  // GPS/IMU files or radar directory mean "no such stream" (logged at info). kNotFound/kParseError for the
  // sequence or its seqinfo.ini; kInvalidArgument for bad options.
  static Expected<std::unique_ptr<ReplaySource>> open(const dataset::SequencePaths& paths,
                                                      const ReplayOptions& options = {});
  // Looks the sequence up by name under a dataset root first.
  static Expected<std::unique_ptr<ReplaySource>> open(const std::string& root, const std::string& sequence,
                                                      const ReplayOptions& options = {});

  ~ReplaySource();
  ReplaySource(const ReplaySource&) = delete;
  ReplaySource& operator=(const ReplaySource&) = delete;

  // The next event; nullopt after the final EndOfSequence or after stop(). Blocks only while the reader
  // thread is behind.
  std::optional<ReplayEvent> next();
  // Ends the replay early (next() returns nullopt); safe from another thread.
  void stop();

  [[nodiscard]] const ReplayPlan& plan() const { return plan_; }
  [[nodiscard]] ReplayCounters counters() const;

 private:
  struct Streams;
  ReplaySource(ReplayPlan plan, ReplayOptions options, std::unique_ptr<Streams> streams);
  std::optional<ReplayEvent> produce();  // reader side: the next event in order
  // A camera frame as published (read and checked unless camera_pixels is off); nullopt when skipped.
  std::optional<CameraFrame> camera_frame(std::uint32_t frame, std::int64_t stamp_ns);
  void reader_loop();

  ReplayPlan plan_;
  ReplayOptions options_;
  std::unique_ptr<Streams> streams_;

  mutable std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::deque<std::optional<ReplayEvent>> queue_;  // nullopt = end
  bool finished_ = false;                         // consumer saw the end
  std::atomic<bool> stop_{false};
  ReplayCounters counters_;  // guarded by mutex_
  std::thread reader_;
};

}  // namespace usvt::ingest
