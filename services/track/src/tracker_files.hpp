#pragma once
// The tracker process's files, without DDS:
//  - the tracks file (MOT rows), appended by write(2) frame by frame and fsync'd at most once a second; what
//  a
//    failed write left unwritten is kept and tried again, and a torn last line (a kill mid-write) is cut when
//    a restarted tracker reopens the file to append;
//  - the state file: the tracker's restart snapshot in an envelope naming the run, the sequence and the last
//    frame tracked, replaced atomically (temporary file, rename), every step's result checked;
//  - the start decision: resume (append, restore) or start fresh, from the state file and the run id.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/mot.hpp"

namespace usvt::track {

struct TracksFileCounters {
  std::uint64_t rows_written = 0;  // rows whose text reached the file
  std::uint64_t write_errors = 0;  // failed write(2) calls (the text is kept and retried)
  std::uint64_t fsyncs = 0;
  std::uint64_t fsync_errors = 0;
  std::uint64_t rows_dropped = 0;    // given up after the unwritten text grew past its bound
  std::uint64_t torn_bytes_cut = 0;  // bytes of a partial last line cut when reopened to append
};

class TracksFile {
 public:
  static constexpr std::int64_t kSyncPeriodNs = 1'000'000'000;  // fsync at most this often
  static constexpr std::size_t kMaxPendingBytes = 64u << 20;    // unwritten text kept for retries

  // `fresh`: create or truncate (a new run); otherwise append, after cutting a torn last line. kIoError
  // naming the path and errno.
  static Expected<TracksFile> open(const std::string& path, bool fresh, std::int64_t now_ns);
  TracksFile(TracksFile&& other) noexcept;
  TracksFile& operator=(TracksFile&& other) noexcept;
  TracksFile(const TracksFile&) = delete;
  TracksFile& operator=(const TracksFile&) = delete;
  ~TracksFile();  // closes (no fsync: call sync() first)

  // Writes the rows (and what an earlier failure left); fsyncs when the last fsync is kSyncPeriodNs old. An
  // error names the file and errno; the unwritten text stays queued.
  Status append(const std::vector<dataset::TrackRow>& rows, std::int64_t now_ns);
  // Writes what is queued and fsyncs now (end of a sequence, stop).
  Status sync(std::int64_t now_ns);

  [[nodiscard]] const TracksFileCounters& counters() const { return counters_; }
  // The frame of the file's last complete row when it was opened to append (0: none).
  [[nodiscard]] std::uint32_t last_frame_at_open() const { return last_frame_at_open_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  TracksFile(std::string path, int fd, std::int64_t now_ns);
  Status write_pending();
  Status fsync_now(std::int64_t now_ns);

  std::string path_;
  int fd_ = -1;
  std::string pending_;           // text not yet written
  std::size_t pending_rows_ = 0;  // rows in pending_
  std::int64_t last_sync_ns_ = 0;
  bool dirty_ = false;  // written since the last fsync
  std::uint32_t last_frame_at_open_ = 0;
  TracksFileCounters counters_;
};

// The state file's content.
struct TrackerState {
  std::string run_id;                  // the run that wrote it (--run-id); empty: none given
  std::string sequence;                // sequence of the last frame tracked
  std::uint32_t frame = 0;             // last frame tracked when the snapshot was taken
  std::int64_t stamp_ns = 0;           // its sensor stamp (0: not known)
  std::vector<std::uint8_t> snapshot;  // Tracker::snapshot()
  bool enveloped = true;               // false: a bare snapshot, as written before the envelope existed
};

std::vector<std::uint8_t> encode_state(const TrackerState& state);
// A file that does not start with the envelope's magic is a bare snapshot (enveloped false). kParseError for
// a damaged envelope.
Expected<TrackerState> decode_state(const std::vector<std::uint8_t>& bytes);

// The whole file; nullopt when it does not exist; kIoError naming path and errno otherwise.
Expected<std::optional<std::vector<std::uint8_t>>> read_whole_file(const std::string& path);
// Writes `path`.tmp, fsyncs it if `durable`, renames it over `path` and then fsyncs the directory if
// `durable`. Every step is checked; the error names the step, the path and errno.
Status replace_file(const std::string& path, const std::vector<std::uint8_t>& bytes, bool durable);
// Renames an existing file to the first free `path`.N (N = 1, 2, ...); the new name, or empty when `path`
// does not exist.
Expected<std::string> move_aside(const std::string& path);

// What the tracker does at start with its state file.
struct StartDecision {
  enum class Mode {
    kFresh,         // no state, or the state of another run: truncate the tracks file
    kResume,        // restore the snapshot, append to the tracks file
    kFreshKeepOld,  // a state that cannot be used: keep the old tracks file (moved aside), start fresh
  } mode = Mode::kFresh;
  std::string why;
  TrackerState state;
};

// `file`: read_whole_file() of the state file; `run_id`: this run's (--run-id, empty: none, resume any
// state).
StartDecision decide_start(const Expected<std::optional<std::vector<std::uint8_t>>>& file,
                           const std::string& run_id);

}  // namespace usvt::track
