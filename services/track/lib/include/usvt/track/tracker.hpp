#pragma once
// The tracker library: one interface, four trackers (ByteTrack, OC-SORT, BoT-SORT, Hybrid-SORT) built on a
// shared Kalman / IoU / assignment / radar core, each optionally using RCM for its second association.
//
// clang-format off
//   auto tracker = usvt::track::make_tracker(
//       usvt::track::make_preset(TrackerKind::kByteTrack, Preset::kReference));
//   for (each frame) {
//     FrameInput in{frame, stamp, dets, ...};
//     auto tracks = (*tracker)->update(in);
//   }
// clang-format on
//
// Frames are 1-based and must be given in order, one update() per camera frame (frames without detections
// too): the reference trackers age and predict per update() call.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/track/config.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::track {

struct FrameInput {
  std::uint32_t frame = 0;  // 1-based camera frame index
  std::int64_t stamp_ns = 0;
  std::vector<Detection> detections;
  bool radar_available = false;        // false: no radar this frame (radar-less), clusters ignored
  std::vector<RadarCluster> clusters;  // image_box / velocity as flagged in each cluster
  GlobalMotion motion;                 // previous -> this frame image motion (BoT-SORT CMC)
  EgoPose ego;                         // this frame's ego pose (fusion's world-frame state), if known
};

// Counters since construction (or restore), for health reporting.
struct TrackerStats {
  std::uint64_t frames = 0;
  std::uint64_t tracks_created = 0;
  std::uint64_t rcm_matches = 0;               // second-stage matches made with RCM
  std::uint64_t radar_keepalive_frames = 0;    // track-frames kept alive on radar alone
  std::uint64_t fusion_coast_frames = 0;       // fusion: track-frames output on radar alone (or held)
  std::uint64_t fusion_relaxed_matches = 0;    // fusion: detections re-found through the track's cluster
  std::uint64_t fusion_coast_holds = 0;        // fusion: coasts held on the prediction (coast_hold_iou)
  std::uint64_t fusion_revivals = 0;           // fusion: lost tracks revived by a new detection's cluster
  std::uint64_t invalid_detections = 0;        // non-finite or non-positive boxes dropped
  std::uint64_t out_of_order_frames = 0;       // frame index not increasing (still processed)
  std::uint64_t capped_frames = 0;             // frames where a memory bound (max_*) removed tracks
  std::uint64_t dropped_class_detections = 0;  // per-class mode: detections of classes beyond max_classes
};

class Tracker {
 public:
  virtual ~Tracker() = default;

  // Tracks output for this frame, in the order the reference tracker returns them.
  virtual std::vector<TrackOutput> update(const FrameInput& input) = 0;

  // The whole state (tracks with filter states, id counter, frame counter) as bytes; restore() on a tracker
  // made from the same configuration continues exactly where the snapshot was taken, and never reuses an id.
  [[nodiscard]] virtual std::vector<std::uint8_t> snapshot() const = 0;
  // kParseError when the bytes are truncated/corrupt or were written by another tracker kind; state unchanged
  // then.
  [[nodiscard]] virtual Status restore(const std::vector<std::uint8_t>& bytes) = 0;

  [[nodiscard]] virtual TrackerKind kind() const = 0;
  [[nodiscard]] virtual const TrackerStats& stats() const = 0;
  // Last id handed out (0 before the first track).
  [[nodiscard]] virtual std::uint64_t last_id() const = 0;
};

// kInvalidArgument when the configuration is not valid (see validate()).
[[nodiscard]] Expected<std::unique_ptr<Tracker>> make_tracker(const TrackerConfig& config);

}  // namespace usvt::track
