#pragma once
// Pacing of a replay. ReplayClock is pure: every call takes the current pacing-clock time, so tests drive it
// with made-up times. Pacer puts it on the monotonic clock and sleeps. Progress turns counts into frames,
// rate and ETA.
//
// Real time: a sample stamped s is due at  anchor_wall + (s - anchor_stamp) / rate; pausing freezes the
// replay and resuming shifts anchor_wall by the paused time, so nothing is skipped or bunched. Lockstep:
// every sample is due at once (the writer's back-pressure sets the pace). The replay window (start offset,
// duration) and looping are the ReplaySource's business (replay_source.hpp); the clock sees only stamps.

#include <atomic>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "usvt/common/status.hpp"

namespace usvt::ingest {

enum class PacingMode { kRealTime, kLockstep };

struct ReplayClockConfig {
  PacingMode mode = PacingMode::kRealTime;
  double rate = 1.0;  // > 0; 2.0 replays twice as fast as recorded
};

[[nodiscard]] Status validate(const ReplayClockConfig& config);

class ReplayClock {
 public:
  explicit ReplayClock(ReplayClockConfig config = {}) : config_(config) {}

  // Nanoseconds until the sample stamped `stamp_ns` is due (0 if due now or late); nullopt while paused. The
  // first call anchors the clock: that sample is due at once.
  std::optional<std::int64_t> wait_ns(std::int64_t stamp_ns, std::int64_t now_ns);

  void toggle_pause(std::int64_t now_ns);
  void pause(std::int64_t now_ns);
  void resume(std::int64_t now_ns);
  [[nodiscard]] bool paused() const { return paused_since_ns_.has_value(); }

  // Async-signal-safe (a lock-free atomic): a SIGUSR1 handler calls this; the toggle is applied at the next
  // call that takes `now_ns` (wait_ns, apply_requests).
  void request_toggle_pause() noexcept { pending_toggles_.fetch_add(1, std::memory_order_relaxed); }
  void apply_requests(std::int64_t now_ns);

  // While paused, lets exactly one more sample through (the control topic's REPLAY_STEP); steps requested
  // while running are dropped when the clock pauses. Safe from any thread (a lock-free atomic). On resume
  // after steps the clock re-anchors at the last stepped sample, so the replay goes on from there without a
  // burst.
  void request_step() noexcept;

  [[nodiscard]] const ReplayClockConfig& config() const { return config_; }

 private:
  ReplayClockConfig config_;
  std::optional<std::pair<std::int64_t, std::int64_t>> anchor_;  // (stamp, wall)
  std::optional<std::int64_t> paused_since_ns_;
  std::atomic<unsigned> pending_toggles_{0};
  std::atomic<unsigned> pending_steps_{0};
  std::optional<std::int64_t> last_stepped_stamp_ns_;
};

// Sleeps on the monotonic clock until a sample is due, in slices of at most `slice_ns` so that pause toggles
// and `stop` are noticed quickly. Returns false if stop became true while waiting.
class Pacer {
 public:
  explicit Pacer(ReplayClock& clock, std::int64_t slice_ns = 50'000'000)
      : clock_(clock), slice_ns_(slice_ns) {}
  bool wait_until_due(std::int64_t stamp_ns, const std::atomic<bool>& stop);

 private:
  ReplayClock& clock_;
  std::int64_t slice_ns_;
};

struct ReplayProgress {
  std::uint64_t frames = 0;        // camera frames published so far (all passes)
  std::uint64_t frames_total = 0;  // frames of all passes; 0 when unknown or looping forever
  double rate_fps = 0.0;           // over the last few seconds
  double eta_s = -1.0;             // < 0 when unknown
  double sensor_time_s = 0.0;      // since the first sample
  bool paused = false;
};

// "frames 120/600 (20.0 %)  29.9 frames/s  ETA 16 s  t=4.0 s" (plus " [paused]").
std::string format_progress(const ReplayProgress& progress);

class ProgressMeter {
 public:
  // `window_ns`: the span the rate is measured over.
  explicit ProgressMeter(std::uint64_t frames_total, std::int64_t window_ns = 2'000'000'000)
      : frames_total_(frames_total), window_ns_(window_ns) {}

  ReplayProgress update(std::uint64_t frames, std::int64_t sensor_time_ns, bool paused, std::int64_t now_ns);

 private:
  std::uint64_t frames_total_;
  std::int64_t window_ns_;
  std::deque<std::pair<std::int64_t, std::uint64_t>> history_;  // (now, frames)
};

}  // namespace usvt::ingest
