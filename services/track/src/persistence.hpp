#pragma once
// The tracks file and the state file of one tracker process (tracker_files.hpp), with their failures logged
// (path and errno) and counted in the stage's health. With a state file, a snapshot is saved before a frame's
// tracks are published whenever the tracker handed out an id since the last one, so a restarted tracker
// never hands an id out again; a restarted tracker appends to the tracks file.
//
// Health: `snapshots_saved`, `snapshot_failures` (a state file not written), `track_rows_written`,
// `tracks_write_errors` (failed writes and fsyncs of the tracks file), `track_rows_dropped`; every failure is
// also one of the stage's errors. The first failure of a kind is logged, then every 100th.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tracker_files.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/runtime/health.hpp"
#include "usvt/track/tracker.hpp"

namespace usvt::track {

// The first failure of a kind and then every 100th, so a full disk does not flood the journal.
[[nodiscard]] bool worth_logging(std::uint64_t failures);

class Persistence {
 public:
  // Empty `out_path`: no tracks file; empty `state_file`: no state file (snapshots only for the topic).
  Persistence(std::string out_path, std::string state_file, std::string run_id, runtime::Health& health);

  // Restores `tracker` from the state file when it may, opens the tracks file. False: cannot go on.
  [[nodiscard]] bool start(Tracker& tracker, std::int64_t now_ns);

  struct FramePosition {
    std::string sequence;
    std::uint32_t frame = 0;
    std::int64_t stamp_ns = 0;
  };

  // Before a frame's tracks are published: saves a snapshot when `periodic` or when ids were handed out
  // since the last one. Returns the snapshot (empty when none was taken) for the latched DDS topic.
  std::vector<std::uint8_t> before_publish(const Tracker& tracker, const FramePosition& at, bool periodic,
                                           std::int64_t now_ns);

  // Appends one frame's rows (before they are published).
  void append(const std::vector<dataset::TrackRow>& rows, std::int64_t now_ns);
  // Writes what is queued and fsyncs (end of a sequence, stop).
  void sync(std::int64_t now_ns);

  [[nodiscard]] std::uint64_t rows_written() const { return tracks_ ? tracks_->counters().rows_written : 0; }
  [[nodiscard]] bool resumed() const { return resumed_; }
  // Where the predecessor stopped: its sequence and the newest frame in its snapshot or tracks file.
  [[nodiscard]] const std::string& resumed_sequence() const { return resumed_sequence_; }
  [[nodiscard]] std::uint32_t resumed_frame() const { return resumed_frame_; }
  // The snapshot frame's stamp, when the snapshot's frame is also the newest in the tracks file (else 0).
  [[nodiscard]] std::int64_t resumed_stamp_ns() const { return resumed_stamp_ns_; }

 private:
  void resume(Tracker& tracker, StartDecision& d);
  bool open_tracks(StartDecision::Mode mode, std::int64_t now_ns);
  void write_state(const TrackerState& state, std::int64_t now_ns);
  void report(const Status& s);

  std::string out_path_, state_file_, run_id_;
  runtime::Health& health_;
  std::optional<TracksFile> tracks_;
  std::uint64_t last_snapshot_id_ = 0, snapshot_failures_ = 0;
  std::int64_t last_state_sync_ns_ = 0;
  bool resumed_ = false;
  std::string resumed_sequence_;
  std::uint32_t resumed_frame_ = 0;
  std::int64_t resumed_stamp_ns_ = 0;
};

}  // namespace usvt::track
