#include "usvt/ingest/flow_window.hpp"

#include <algorithm>
#include <string>

namespace usvt::ingest {

Status validate(const FlowConfig& config) {
  if (config.window_frames > kMaxFlowWindowFrames) {
    return error(StatusCode::kInvalidArgument,
                 "ingest.replay.flow.window_frames: " + std::to_string(config.window_frames) + " is above " +
                     std::to_string(kMaxFlowWindowFrames));
  }
  if (!(config.credit_timeout_s > 0.0)) {
    return error(StatusCode::kInvalidArgument, "ingest.replay.flow.credit_timeout_s: must be > 0");
  }
  return Status::ok();
}

void FlowWindow::published(std::int64_t stamp_ns) {
  in_flight_.push_back(stamp_ns);
  max_in_flight_ = std::max(max_in_flight_, in_flight_.size());
}

std::size_t FlowWindow::credited(std::int64_t stamp_ns) {
  std::size_t settled = 0;
  while (!in_flight_.empty() && in_flight_.front() <= stamp_ns) {
    in_flight_.pop_front();
    ++settled;
  }
  if (settled > 0) ++credits_;
  return settled;
}

std::size_t FlowWindow::forget_in_flight() {
  const std::size_t forgotten = in_flight_.size();
  in_flight_.clear();
  return forgotten;
}

}  // namespace usvt::ingest
