#include "persistence.hpp"

#include <utility>

#include "usvt/common/log.hpp"

namespace usvt::track {

bool worth_logging(std::uint64_t failures) {
  return failures == 1 || failures % 100 == 0;
}

Persistence::Persistence(std::string out_path, std::string state_file, std::string run_id,
                         runtime::Health& health)
    : out_path_(std::move(out_path)),
      state_file_(std::move(state_file)),
      run_id_(std::move(run_id)),
      health_(health) {}

bool Persistence::start(Tracker& tracker, std::int64_t now_ns) {
  StartDecision d{StartDecision::Mode::kFresh, "no --state-file", {}};
  if (!state_file_.empty()) d = decide_start(read_whole_file(state_file_), run_id_);
  if (d.mode == StartDecision::Mode::kResume) resume(tracker, d);
  if (d.mode == StartDecision::Mode::kFreshKeepOld) {
    log::get().error("{}: {}: starting fresh, ids from 1", state_file_, d.why);
    health_.add_error();
  } else if (d.mode == StartDecision::Mode::kFresh && !state_file_.empty()) {
    log::get().info("{}: {}: starting fresh", state_file_, d.why);
  }
  last_snapshot_id_ = tracker.last_id();
  return open_tracks(d.mode, now_ns);
}

std::vector<std::uint8_t> Persistence::before_publish(const Tracker& tracker, const FramePosition& at,
                                                      bool periodic, std::int64_t now_ns) {
  const bool new_ids = !state_file_.empty() && tracker.last_id() > last_snapshot_id_;
  if (!periodic && !new_ids) return {};
  std::vector<std::uint8_t> bytes = tracker.snapshot();
  last_snapshot_id_ = tracker.last_id();
  if (!state_file_.empty()) write_state({run_id_, at.sequence, at.frame, at.stamp_ns, bytes, true}, now_ns);
  return bytes;
}

void Persistence::append(const std::vector<dataset::TrackRow>& rows, std::int64_t now_ns) {
  if (!tracks_) return;
  report(tracks_->append(rows, now_ns));
}

void Persistence::sync(std::int64_t now_ns) {
  if (tracks_) report(tracks_->sync(now_ns));
}

void Persistence::resume(Tracker& tracker, StartDecision& d) {
  if (auto s = tracker.restore(d.state.snapshot); !s.is_ok()) {
    d = {StartDecision::Mode::kFreshKeepOld, s.to_string(), {}};
    return;
  }
  resumed_ = true;
  resumed_sequence_ = d.state.sequence;
  resumed_frame_ = d.state.frame;
  resumed_stamp_ns_ = d.state.stamp_ns;
  log::get().info("resumed from {}: last id {}, sequence '{}' frame {}", state_file_, tracker.last_id(),
                  d.state.sequence, d.state.frame);
}

bool Persistence::open_tracks(StartDecision::Mode mode, std::int64_t now_ns) {
  if (out_path_.empty()) return true;
  if (mode == StartDecision::Mode::kFreshKeepOld) {
    auto moved = move_aside(out_path_);
    if (!moved) {
      log::get().error("{}", moved.status().to_string());
      return false;
    }
    if (!moved->empty()) log::get().warn("{}: the old tracks moved to {}", out_path_, *moved);
  }
  auto opened = TracksFile::open(out_path_, mode != StartDecision::Mode::kResume, now_ns);
  if (!opened) {
    log::get().error("{}", opened.status().to_string());
    return false;
  }
  tracks_.emplace(std::move(*opened));
  const auto& c = tracks_->counters();
  if (c.torn_bytes_cut > 0)
    log::get().warn("{}: cut a torn last line ({} bytes)", out_path_, c.torn_bytes_cut);
  if (tracks_->last_frame_at_open() > resumed_frame_) {
    resumed_frame_ = tracks_->last_frame_at_open();
    resumed_stamp_ns_ = 0;  // the rows carry no stamp: frame index alone
  }
  if (resumed_) log::get().info("appending to {} after frame {}", out_path_, resumed_frame_);
  return true;
}

void Persistence::write_state(const TrackerState& state, std::int64_t now_ns) {
  const bool durable = now_ns - last_state_sync_ns_ >= TracksFile::kSyncPeriodNs;
  if (auto s = replace_file(state_file_, encode_state(state), durable); !s.is_ok()) {
    health_.add("snapshot_failures");
    health_.add_error();
    if (worth_logging(++snapshot_failures_))
      log::get().error("snapshot not saved ({} so far): {}", snapshot_failures_, s.to_string());
    return;
  }
  if (durable) last_state_sync_ns_ = now_ns;
  health_.add("snapshots_saved");
}

void Persistence::report(const Status& s) {
  const auto& c = tracks_->counters();
  health_.set("track_rows_written", c.rows_written);
  health_.set("tracks_write_errors", c.write_errors + c.fsync_errors);
  health_.set("track_rows_dropped", c.rows_dropped);
  if (s.is_ok()) return;
  health_.add_error();
  if (worth_logging(c.write_errors + c.fsync_errors))
    log::get().error("{} ({} rows dropped so far)", s.to_string(), c.rows_dropped);
}

}  // namespace usvt::track
