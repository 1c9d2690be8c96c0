#pragma once
// usvt-ingest's lockstep flow control over DDS: credits are the tracker's own track lists (usvt/track/tracks,
// read with a keep-last reliable reader, so reading them never back-pressures the tracker). Before a camera
// frame goes out, await() holds ingest until fewer than the window's frames are in flight. If no tracker is
// matched, or no credit comes within the credit timeout, ingest writes on without credit (the DDS queues'
// back-pressure still paces it and nothing is lost); that is logged and counted, and the next credit restores
// the window. A newly matched tracker (a restart) settles the frames its predecessor never tracked.

#include <memory>
#include <string>

#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/types.hpp"
#include "usvt/ingest/flow_window.hpp"

namespace usvt::ingest_node {

class FlowControl {
 public:
  static Expected<std::unique_ptr<FlowControl>> create(dds::Node& node, const ingest::FlowConfig& config,
                                                       std::string sequence);
  // Blocks until at most `max_in_flight` frames are in flight, no tracker is matched, the credit timeout
  // passed (then writes go on uncredited until the next credit) or shutdown.
  void await(std::size_t max_in_flight);
  // Room for one more frame (window - 1 in flight).
  void await_room() {
    if (window_.enabled()) await(window_.window_frames() - 1);
  }
  // A camera frame stamped `stamp_ns` went out.
  void published(std::int64_t stamp_ns);
  // Takes the credits that arrived and notices a tracker restart; never blocks.
  void poll();
  [[nodiscard]] bool tracker_matched() const { return matched_ > 0; }
  [[nodiscard]] std::size_t in_flight() const { return window_.in_flight(); }
  [[nodiscard]] std::uint32_t window_frames() const { return window_.window_frames(); }
  // Counters into the stage's health, and a summary line.
  void report() const;
  [[nodiscard]] std::string summary() const;

 private:
  FlowControl(dds::Node& node, const ingest::FlowConfig& config, std::string sequence,
              dds::Input<usvt_msg_TrackList> input, dds::WaitSet waitset);

  dds::Node& node_;
  ingest::FlowConfig config_;
  std::string sequence_;
  dds::Input<usvt_msg_TrackList> input_;
  dds::WaitSet waitset_;
  runtime::CallbackRegistration wake_on_stop_;
  ingest::FlowWindow window_;
  std::uint32_t matched_ = 0;
  std::uint32_t matched_total_ = 0;  // trackers ever matched
  bool uncredited_ = false;          // a credit timed out; writing on until the next credit
  std::uint64_t credit_timeouts_ = 0, uncredited_frames_ = 0, tracker_changes_ = 0, frames_forgotten_ = 0;
};

}  // namespace usvt::ingest_node
