#include "flow_control.hpp"

#include <algorithm>
#include <chrono>
#include <utility>

#include "usvt/common/log.hpp"
#include "usvt/runtime/health.hpp"

namespace usvt::ingest_node {

Expected<std::unique_ptr<FlowControl>> FlowControl::create(dds::Node& node, const ingest::FlowConfig& config,
                                                           std::string sequence) {
  if (auto s = ingest::validate(config); !s.is_ok()) return s;
  // Keep-last: ingest only needs the newest credit, and a reader that never refuses a sample never makes the
  // tracker's lockstep writer wait.
  auto input = dds::make_input<usvt_msg_TrackList>(node.participant(), dds::topics::kTracks,
                                                   dds::QosProfile::kReliable, 16);
  if (!input) return input.status();
  auto waitset = dds::WaitSet::create(node.participant());
  if (!waitset) return waitset.status();
  if (auto s = waitset->attach_reader(input->reader.handle(), 1); !s.is_ok()) return s;
  return std::unique_ptr<FlowControl>(
      new FlowControl(node, config, std::move(sequence), std::move(*input), std::move(*waitset)));
}

FlowControl::FlowControl(dds::Node& node, const ingest::FlowConfig& config, std::string sequence,
                         dds::Input<usvt_msg_TrackList> input, dds::WaitSet waitset)
    : node_(node),
      config_(config),
      sequence_(std::move(sequence)),
      input_(std::move(input)),
      waitset_(std::move(waitset)),
      window_(config.window_frames) {
  wake_on_stop_ = node_.service().on_stop([this] { waitset_.wake(); });
}

void FlowControl::poll() {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(input_.reader.handle(), &st) == DDS_RETCODE_OK) {
    if (st.total_count > matched_total_ && matched_total_ > 0) {
      // A new tracker (a restart): what was in flight at its predecessor is never tracked.
      ++tracker_changes_;
      const std::size_t forgotten = window_.forget_in_flight();
      frames_forgotten_ += forgotten;
      log::get().warn("flow control: a new tracker matched; {} frames in flight at the previous one settled",
                      forgotten);
    }
    matched_total_ = st.total_count;
    matched_ = st.current_count;
  }
  for (auto& s : dds::take_all(input_, node_.health())) {
    if (sequence_ != s->header.sequence_name) continue;
    window_.credited(s->header.stamp_ns);
    if (uncredited_) {
      uncredited_ = false;
      log::get().info("flow control: credits again, window of {} frames restored", window_.window_frames());
    }
  }
}

void FlowControl::await(std::size_t max_in_flight) {
  const std::int64_t start_ns = runtime::monotonic_ns();
  const auto timeout_ns = static_cast<std::int64_t>(config_.credit_timeout_s * 1e9);
  for (;;) {
    poll();
    if (window_.in_flight() <= max_in_flight || node_.cancel_flag()->load()) return;
    if (uncredited_ || matched_ == 0) {
      ++uncredited_frames_;
      return;
    }
    const std::int64_t waited_ns = runtime::monotonic_ns() - start_ns;
    if (waited_ns >= timeout_ns) {
      ++credit_timeouts_;
      ++uncredited_frames_;
      uncredited_ = true;
      log::get().warn(
          "flow control: no credit from the tracker for {:.1f} s with {} frames in flight; writing on "
          "without credit (DDS back-pressure) until the next one",
          config_.credit_timeout_s, window_.in_flight());
      return;
    }
    // Wake on a credit, else at least every 100 ms to notice a tracker that went away.
    const auto wait_ms = std::min<std::int64_t>(100, (timeout_ns - waited_ns) / 1000000 + 1);
    if (auto woke = waitset_.wait(std::chrono::milliseconds(wait_ms)); !woke) {
      log::get().error("flow control: {}", woke.status().to_string());
      uncredited_ = true;
      return;
    }
  }
}

void FlowControl::published(std::int64_t stamp_ns) {
  window_.published(stamp_ns);
}

void FlowControl::report() const {
  auto& h = node_.health();
  h.set("flow_window_frames", window_.window_frames());
  h.set("max_frames_in_flight", window_.max_in_flight());
  h.set("frames_in_flight", window_.in_flight());
  h.set("flow_credits", window_.credits());
  h.set("credit_timeouts", credit_timeouts_);
  h.set("uncredited_frames", uncredited_frames_);
  h.set("tracker_changes", tracker_changes_);
}

std::string FlowControl::summary() const {
  return "window " + std::to_string(window_.window_frames()) + " frames, at most " +
         std::to_string(window_.max_in_flight()) + " in flight, " + std::to_string(window_.credits()) +
         " credits, " + std::to_string(credit_timeouts_) + " credit timeouts, " +
         std::to_string(uncredited_frames_) + " frames without credit, " + std::to_string(tracker_changes_) +
         " tracker changes (" + std::to_string(frames_forgotten_) + " frames settled by them)";
}

}  // namespace usvt::ingest_node
