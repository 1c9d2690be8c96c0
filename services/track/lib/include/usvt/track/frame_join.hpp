#pragma once
// The tracker process's input join, without DDS: the detections, the radar clusters and (when the tracker
// needs it) the synced frame's ego pose of one camera frame are handed to the tracker together, frames in
// increasing order.
//
// Each input stream arrives in frame order, so when the oldest waiting frames of the detections and the
// clusters differ, the older one will never get its partner: detections are tracked alone (camera-only),
// clusters are dropped. A frame waits for its clusters, and for its pose until a later frame's pose came;
// in live mode at most `join_timeout_ns` after its detections arrived (then camera-only, or without its
// pose), in lockstep mode as long as it takes. Frames the caller's order guard refuses (going backwards) are
// dropped with their clusters. After the end-of-sequence marker the sequence is complete once nothing waits
// and every announced frame was tracked, or the input has been quiet for `eos_grace_ns` (live mode) or
// `lockstep_stall_ns` (lockstep: frames lost upstream), or a resumed tracker reached the announced last
// frame.
//
//   FrameJoin join(options, now_ns);
//   join.add_detections(std::move(detections), source_stamp_ns, now_ns);  // as samples arrive
//   join.add_clusters(std::move(clusters), source_stamp_ns);
//   join.add_pose(frame, pose);
//   while (auto step = join.next(now_ns, accepts)) { ... }  // kTrack: track step->frame
//   if (auto end = join.take_completed(now_ns, progress)) { ... }

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "usvt/types/perception.hpp"

namespace usvt::track {

struct FrameJoinOptions {
  bool radar = true;       // false (--no-radar): clusters are ignored, frames wait for none
  bool need_pose = false;  // the tracker needs each frame's ego pose (IMU camera motion, fusion)
  bool lockstep = false;   // wait for every part as long as it takes; never give a frame up
  std::int64_t join_timeout_ns = 500'000'000;  // live mode: longest wait for a frame's clusters or pose
  std::int64_t eos_grace_ns = 2'000'000'000;   // live mode: quiet input after the marker ends the sequence
  // Lockstep mode: input quiet this long after the marker means a stage lost frames (they never come): the
  // sequence ends without them, which the caller reports as an error, instead of waiting for ever.
  std::int64_t lockstep_stall_ns = 30'000'000'000;
};

// A frame ready to be tracked.
struct JoinedFrame {
  FrameDetections detections;
  std::int64_t source_stamp_ns = 0;       // when the detections' sample entered this run
  std::optional<FrameClusters> clusters;  // empty: none (radar off, or they did not come)
  std::int64_t radar_source_ns = 0;       // the clusters' source stamp (0 without clusters)
  std::optional<EgoPose> pose;            // the frame's ego pose, when it came
};

struct JoinStep {
  enum class Kind {
    kTrack,                      // `frame` is ready: track it
    kRefused,                    // the caller refused the oldest detections (frames going backwards): dropped
    kClustersWithoutDetections,  // the oldest clusters' detections will not come: dropped
  } kind = Kind::kTrack;
  JoinedFrame frame;         // kTrack: the frame; kRefused: its detections (sequence and frame index)
  bool camera_only = false;  // kTrack with radar on: tracked without clusters, they did not come in time
};

// The end-of-sequence marker's content that the join needs.
struct SequenceEnd {
  std::string sequence;
  std::uint32_t last_frame = 0;     // the highest camera frame published
  std::uint64_t camera_frames = 0;  // frames announced
};

// Where the tracker stands, for the end of a sequence.
struct TrackProgress {
  bool resumed = false;         // restored from a predecessor's state (whose frames it never counted)
  std::string newest_sequence;  // sequence and frame of the newest frame tracked
  std::uint32_t newest_frame = 0;
};

struct FrameJoinCounters {
  std::uint64_t frames_released = 0;  // kTrack steps
  std::uint64_t camera_only_frames = 0;
  std::uint64_t clusters_without_detections = 0;
  std::uint64_t frames_refused = 0;
};

class FrameJoin {
 public:
  static constexpr std::size_t kMaxPoses = 1024;  // poses kept while detections do not come

  // `start_ns`: now, the quiet-input clock's start.
  FrameJoin(FrameJoinOptions options, std::int64_t start_ns);

  // A frame's parts; a second one for the same frame replaces the first.
  void add_detections(FrameDetections detections, std::int64_t source_stamp_ns, std::int64_t arrival_ns);
  void add_clusters(FrameClusters clusters, std::int64_t source_stamp_ns);  // ignored with radar off
  void add_pose(std::uint32_t frame, const EgoPose& pose);                  // ignored without need_pose
  // Any input arrived (the live-mode end-of-sequence grace counts from the last one).
  void input_arrived(std::int64_t now_ns) { last_input_ns_ = now_ns; }
  // The end-of-sequence marker; a later one replaces it.
  void end_of_sequence(SequenceEnd end) { end_ = std::move(end); }

  // The next thing to do at `now_ns`, nullopt when the oldest frame must wait (or nothing waits). `accepts`
  // says whether the oldest waiting detections may be tracked now (the caller's order guard); it is asked
  // again after each kTrack step, so the caller records a tracked frame before the next call.
  [[nodiscard]] std::optional<JoinStep> next(std::int64_t now_ns,
                                             const std::function<bool(const FrameDetections&)>& accepts);

  // The marker's sequence once it is complete (then the marker is consumed); nullopt otherwise.
  [[nodiscard]] std::optional<SequenceEnd> take_completed(std::int64_t now_ns, const TrackProgress& progress);

  [[nodiscard]] const FrameJoinCounters& counters() const { return counters_; }
  [[nodiscard]] std::size_t waiting_detections() const { return detections_.size(); }
  [[nodiscard]] std::size_t waiting_clusters() const { return clusters_.size(); }
  [[nodiscard]] std::size_t waiting_poses() const { return poses_.size(); }
  [[nodiscard]] bool end_pending() const { return end_.has_value(); }

 private:
  struct PendingDetections {
    FrameDetections detections;
    std::int64_t source_stamp_ns = 0;
    std::int64_t arrival_ns = 0;
  };
  struct PendingClusters {
    FrameClusters clusters;
    // When the newer of the frame's camera image and radar scan was published.
    std::int64_t source_stamp_ns = 0;
  };

  JoinStep release(std::map<std::uint32_t, PendingDetections>::iterator det,
                   std::map<std::uint32_t, PendingClusters>::iterator radar);

  FrameJoinOptions options_;
  std::map<std::uint32_t, PendingDetections> detections_;
  std::map<std::uint32_t, PendingClusters> clusters_;
  std::map<std::uint32_t, EgoPose> poses_;
  std::optional<SequenceEnd> end_;
  std::int64_t last_input_ns_ = 0;
  FrameJoinCounters counters_;
};

}  // namespace usvt::track
