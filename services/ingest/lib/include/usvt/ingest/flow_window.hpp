#pragma once
// Application-level flow control of a lockstep replay: ingest keeps at most `window_frames` camera frames in
// flight beyond the last frame the tracker has published, so no DDS queue on the way ever fills and no
// reliable write has to block. Pure bookkeeping (no DDS, no clock): the process feeds it the stamps of the
// frames it publishes and of the track lists it receives.
//
// Credit: a track list stamped s means the frame stamped s and every older one are done (a frame the
// pipeline dropped, or lost with a restarted stage, is settled by the next one tracked). Stamps increase
// across loop passes, so the bookkeeping never confuses two passes.

#include <cstddef>
#include <cstdint>
#include <deque>

#include "usvt/common/status.hpp"

namespace usvt::ingest {

struct FlowConfig {
  std::uint32_t window_frames = 0;  // frames in flight beyond the tracker's last output; 0: flow control off
  double credit_timeout_s = 5.0;    // longest wait for a credit before writing on without one
};

// kInvalidArgument naming the key when window_frames is above kMaxFlowWindowFrames or the timeout <= 0.
[[nodiscard]] Status validate(const FlowConfig& config);

// The largest window: lockstep DDS queues hold at least usvt::dds::kLockstepMinSamples (64) samples, and a
// frame puts up to two IMU samples and one of each other stream in flight.
inline constexpr std::uint32_t kMaxFlowWindowFrames = 24;

class FlowWindow {
 public:
  explicit FlowWindow(std::uint32_t window_frames) : window_(window_frames) {}

  [[nodiscard]] bool enabled() const { return window_ > 0; }
  [[nodiscard]] std::uint32_t window_frames() const { return window_; }
  // Another frame may go out now.
  [[nodiscard]] bool has_room() const { return !enabled() || in_flight_.size() < window_; }
  // A camera frame stamped `stamp_ns` was published.
  void published(std::int64_t stamp_ns);
  // The tracker published the frame stamped `stamp_ns`: it and every older frame are settled. Returns how
  // many frames this settled.
  std::size_t credited(std::int64_t stamp_ns);
  // A new tracker took over: frames in flight at its predecessor will never be credited. Returns how many
  // were forgotten.
  std::size_t forget_in_flight();

  [[nodiscard]] std::size_t in_flight() const { return in_flight_.size(); }
  // The most frames ever in flight right after a publish.
  [[nodiscard]] std::size_t max_in_flight() const { return max_in_flight_; }
  [[nodiscard]] std::uint64_t credits() const { return credits_; }

 private:
  std::uint32_t window_;
  std::deque<std::int64_t> in_flight_;  // stamps of published, not yet credited frames, oldest first
  std::size_t max_in_flight_ = 0;
  std::uint64_t credits_ = 0;
};

}  // namespace usvt::ingest
