#pragma once
// The synchronizer: a deterministic, push-based state machine with no clock and no DDS of its own. Inputs are
// pushed as they arrive; poll() returns the camera frames whose decision is final, in stamp order, each with
// its radar scan (points filtered, compensated and projected) and its ego pose.
//
// Pairing: a camera frame at t takes the radar scan whose stamp on the camera clock (radar stamp + offset) is
// nearest to t, if |difference| <= tolerance; on a tie the earlier scan. Otherwise the frame is radar-less.
//
// Decisions:
//  - lockstep (replay): a frame is released only when nothing that arrives later can change it: the radar
//  stream
//    has delivered a scan at or beyond t + tolerance (on the camera clock), or has ended, or is not expected;
//    and GPS and IMU have each delivered a sample at or after t (so t is bracketed), or ended, or are not
//    expected. The outcome depends only on the inputs, never on the order in which the streams interleave,
//    provided each stream is delivered in its own stamp order (as a reliable keep-all replay does).
//  - live: the same exact rule, or the frame's wait deadline (receive_ns, else stamp, + live_max_wait) passed
//  at
//    poll(now): then it goes with the best scan so far (flag kSyncLateRadar when the radar decision was not
//    final) and an interpolated or extrapolated pose. GPS/IMU hold frames in live mode only with
//    live_wait_for_pose. With live_causal_radar, a frame that already has a scan within tolerance goes at
//    once with the nearest scan received so far (no wait for a possibly nearer later scan).
//
// Stream hygiene, per stream (each kind counted, the 1st, 10th, 100th... occurrence logged):
//  - duplicate stamp: dropped;
//  - out of order (older than the newest, by less than the jump threshold): used if still useful, else
//  dropped
//    as late;
//  - jump forward (gap beyond the jump threshold): counted, kept;
//  - jump backward beyond the threshold: a new epoch of that stream: its buffer is cleared (camera: pending
//    frames are released at once with what is there, flag kSyncForcedRelease).
// A change of CameraFrameMeta::sequence releases the pending frames (flag kSyncForcedRelease); call reset()
// between sequences to also clear the buffers and the ENU anchor.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/geometry/camera_model.hpp"
#include "usvt/sync/ego_pose.hpp"
#include "usvt/sync/sync_config.hpp"
#include "usvt/types/calibration.hpp"
#include "usvt/types/perception.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::sync {

enum class Stream { kCamera = 0, kRadar = 1, kGps = 2, kImu = 3 };
inline constexpr int kNumStreams = 4;
const char* to_string(Stream stream);

// What the synchronizer needs of a camera frame (the image itself stays with its producer).
struct CameraFrameMeta {
  std::string sequence;
  std::uint32_t frame = 0;       // 1-based frame index
  std::int64_t stamp_ns = 0;     // camera clock
  std::uint64_t camera_seq = 0;  // seq of the CameraImage sample
  std::int64_t receive_ns = 0;   // live mode: arrival time on the clock poll() is given; 0 = use stamp_ns
};

struct StreamCounters {
  std::uint64_t received = 0;
  std::uint64_t accepted = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t out_of_order = 0;  // accepted although older than the newest
  std::uint64_t late_dropped = 0;  // too old to matter any more
  std::uint64_t jumps_forward = 0;
  std::uint64_t jumps_backward = 0;
  std::uint64_t invalid = 0;           // invalid GPS fix, non-finite IMU angles
  std::uint64_t overflow_dropped = 0;  // buffer cap reached, oldest dropped
};

struct SyncCounters {
  StreamCounters streams[kNumStreams];
  std::uint64_t frames_released = 0;
  std::uint64_t radar_less = 0;
  std::uint64_t late_radar = 0;       // live deadline passed before the radar decision was final
  std::uint64_t live_timeouts = 0;    // live deadline releases (radar or pose not final)
  std::uint64_t forced_releases = 0;  // pending-frame cap, camera jump back, sequence change, flush()
  std::uint64_t pose_extrapolated = 0;
  std::uint64_t no_pose = 0;
  std::uint64_t no_calibration = 0;        // frames released before any calibration was set
  std::uint64_t radar_scans_unpaired = 0;  // scans discarded without ever being paired
  std::uint64_t sequence_changes = 0;
  std::uint64_t non_finite_points_dropped = 0;
  std::uint64_t frames_with_dropped_points = 0;
  std::uint64_t comp_velocity_computed = 0;
  std::uint64_t points_in_image = 0;
  std::uint64_t points_behind_camera = 0;
  std::uint64_t points_outside_image = 0;

  [[nodiscard]] const StreamCounters& stream(Stream s) const { return streams[static_cast<int>(s)]; }
  StreamCounters& stream(Stream s) { return streams[static_cast<int>(s)]; }
};

class Synchronizer {
 public:
  // Check a config built in code with validate(config) first (read_sync_config already rejects bad values).
  explicit Synchronizer(const SyncConfig& config);

  // Validates (validate_calibration) and takes the calibration for the frames released from now on; bumps
  // calibration_revision(). On error the previous calibration stays.
  [[nodiscard]] Status set_calibration(const Calibration& calib);
  [[nodiscard]] bool has_calibration() const { return camera_.has_value(); }
  [[nodiscard]] std::uint64_t calibration_revision() const { return calibration_revision_; }
  // Offset added to radar stamps: the calibration's or the configured one (SyncConfig).
  [[nodiscard]] std::int64_t radar_time_offset_ns() const;

  // Streams not expected are never waited for (all expected by default).
  void set_expected_streams(bool radar, bool gps, bool imu);
  // No more samples will come on `stream` (end of a replay, or a sensor declared dead).
  void mark_end_of_stream(Stream stream);

  void push_camera(const CameraFrameMeta& frame);
  void push_radar(const RadarScan& scan);
  void push_radar(RadarScan&& scan);
  void push_gps(const GpsFix& fix);
  void push_imu(const ImuSample& sample);

  // Frames whose decision is final (see above), oldest first. `now_ns` is only used in live mode.
  [[nodiscard]] std::vector<SyncedFrame> poll(std::int64_t now_ns, bool lockstep);
  // Releases every pending frame now with what has arrived (flag kSyncForcedRelease).
  [[nodiscard]] std::vector<SyncedFrame> flush();
  // Forgets all buffered inputs, stream states and the ENU anchor (keeps config, calibration, counters and
  // the expected-stream settings).
  void reset();

  [[nodiscard]] const SyncCounters& counters() const { return counters_; }
  [[nodiscard]] std::size_t pending_frames() const { return pending_.size(); }
  [[nodiscard]] std::size_t buffered_radar_scans() const { return radar_.size(); }
  [[nodiscard]] const SyncConfig& config() const { return config_; }

 private:
  [[nodiscard]] bool radar_within_tolerance(std::int64_t frame_ns) const;
  struct StreamState {
    bool expected = true;
    bool ended = false;
    bool has_newest = false;
    std::int64_t newest_ns = 0;
  };
  struct RadarEntry {
    RadarScan scan;
    bool paired = false;
  };
  enum class Arrival { kAccept, kDrop, kNewEpoch };

  Arrival classify(Stream stream, std::int64_t stamp_ns, bool duplicate, bool too_old);
  void note(std::uint64_t& counter, Stream stream, const char* what, std::int64_t stamp_ns);
  void accept_radar(RadarScan&& scan);
  [[nodiscard]] bool radar_final(std::int64_t frame_ns) const;
  [[nodiscard]] bool pose_stream_final(Stream stream, std::int64_t frame_ns) const;
  SyncedFrame build(const CameraFrameMeta& meta, std::uint32_t extra_flags);
  void release_all_pending(std::uint32_t extra_flags, bool prune);
  void prune_after_release(std::int64_t frame_ns);
  void drop_radar_entry(std::size_t index);

  SyncConfig config_;
  std::optional<geometry::CameraModel> camera_;
  std::int64_t calibration_offset_ns_ = 0;
  std::uint64_t calibration_revision_ = 0;

  StreamState states_[kNumStreams];
  std::vector<CameraFrameMeta> pending_;  // sorted by stamp
  std::vector<RadarEntry> radar_;         // sorted by stamp
  EgoPoseEstimator pose_;
  std::vector<SyncedFrame> ready_;  // released out of band (forced), returned by the next poll()
  std::string sequence_;
  bool has_released_ = false;
  std::int64_t last_released_ns_ = 0;
  SyncCounters counters_;
};

}  // namespace usvt::sync
