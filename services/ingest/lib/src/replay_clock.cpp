#include "usvt/ingest/replay_clock.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "usvt/ingest/sensor_clock.hpp"

namespace usvt::ingest {

Status validate(const ReplayClockConfig& config) {
  if (!(config.rate > 0.0) || !std::isfinite(config.rate)) {
    return error(StatusCode::kInvalidArgument, "replay rate must be a finite number > 0");
  }
  return Status::ok();
}

void ReplayClock::apply_requests(std::int64_t now_ns) {
  unsigned toggles = pending_toggles_.exchange(0, std::memory_order_relaxed);
  for (; toggles > 0; --toggles)
    toggle_pause(now_ns);
}

std::optional<std::int64_t> ReplayClock::wait_ns(std::int64_t stamp_ns, std::int64_t now_ns) {
  apply_requests(now_ns);
  if (paused()) {
    unsigned steps = pending_steps_.load(std::memory_order_relaxed);
    while (steps > 0 && !pending_steps_.compare_exchange_weak(steps, steps - 1, std::memory_order_relaxed)) {
    }
    if (steps == 0) return std::nullopt;
    last_stepped_stamp_ns_ = stamp_ns;
    return 0;
  }
  if (config_.mode == PacingMode::kLockstep) return 0;
  if (!anchor_) {
    anchor_ = std::make_pair(stamp_ns, now_ns);
    return 0;
  }
  const double sensor_elapsed = static_cast<double>(stamp_ns - anchor_->first);
  const auto due = anchor_->second + static_cast<std::int64_t>(std::llround(sensor_elapsed / config_.rate));
  return std::max<std::int64_t>(0, due - now_ns);
}

void ReplayClock::request_step() noexcept {
  pending_steps_.fetch_add(1, std::memory_order_relaxed);
}

void ReplayClock::pause(std::int64_t now_ns) {
  if (paused_since_ns_) return;
  paused_since_ns_ = now_ns;
  pending_steps_.store(0, std::memory_order_relaxed);  // steps asked for while running are ignored
}

void ReplayClock::resume(std::int64_t now_ns) {
  if (!paused_since_ns_) return;
  if (last_stepped_stamp_ns_) {
    anchor_ = std::make_pair(*last_stepped_stamp_ns_, now_ns);
  } else if (anchor_) {
    anchor_->second += now_ns - *paused_since_ns_;
  }
  last_stepped_stamp_ns_.reset();
  pending_steps_.store(0, std::memory_order_relaxed);
  paused_since_ns_.reset();
}

void ReplayClock::toggle_pause(std::int64_t now_ns) {
  if (paused()) {
    resume(now_ns);
  } else {
    pause(now_ns);
  }
}

bool Pacer::wait_until_due(std::int64_t stamp_ns, const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) {
    const std::optional<std::int64_t> wait = clock_.wait_ns(stamp_ns, monotonic_now_ns());
    if (wait && *wait == 0) return true;
    const std::int64_t nap = wait ? std::min(*wait, slice_ns_) : slice_ns_;
    std::this_thread::sleep_for(std::chrono::nanoseconds(nap));
  }
  return false;
}

std::string format_progress(const ReplayProgress& p) {
  char buffer[160];
  if (p.frames_total > 0) {
    std::snprintf(buffer, sizeof(buffer), "frames %llu/%llu (%.1f %%)",
                  static_cast<unsigned long long>(p.frames), static_cast<unsigned long long>(p.frames_total),
                  100.0 * static_cast<double>(p.frames) / static_cast<double>(p.frames_total));
  } else {
    std::snprintf(buffer, sizeof(buffer), "frames %llu", static_cast<unsigned long long>(p.frames));
  }
  std::string text = buffer;
  std::snprintf(buffer, sizeof(buffer), "  %.1f frames/s", p.rate_fps);
  text += buffer;
  if (p.eta_s >= 0.0) {
    std::snprintf(buffer, sizeof(buffer), "  ETA %.0f s", p.eta_s);
    text += buffer;
  }
  std::snprintf(buffer, sizeof(buffer), "  t=%.1f s", p.sensor_time_s);
  text += buffer;
  if (p.paused) text += " [paused]";
  return text;
}

ReplayProgress ProgressMeter::update(std::uint64_t frames, std::int64_t sensor_time_ns, bool paused,
                                     std::int64_t now_ns) {
  history_.emplace_back(now_ns, frames);
  while (history_.size() > 2 && now_ns - history_[1].first >= window_ns_)
    history_.pop_front();
  ReplayProgress p;
  p.frames = frames;
  p.frames_total = frames_total_;
  p.sensor_time_s = static_cast<double>(sensor_time_ns) * 1e-9;
  p.paused = paused;
  const auto& oldest = history_.front();
  const double span_s = static_cast<double>(now_ns - oldest.first) * 1e-9;
  if (span_s > 0.0 && frames >= oldest.second) {
    p.rate_fps = static_cast<double>(frames - oldest.second) / span_s;
  }
  if (frames_total_ > 0 && p.rate_fps > 0.0 && !paused) {
    p.eta_s = static_cast<double>(frames_total_ > frames ? frames_total_ - frames : 0) / p.rate_fps;
  }
  return p;
}

}  // namespace usvt::ingest
