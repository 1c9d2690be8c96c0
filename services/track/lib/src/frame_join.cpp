#include "usvt/track/frame_join.hpp"

#include <utility>

namespace usvt::track {

FrameJoin::FrameJoin(FrameJoinOptions options, std::int64_t start_ns)
    : options_(options), last_input_ns_(start_ns) {}

void FrameJoin::add_detections(FrameDetections detections, std::int64_t source_stamp_ns,
                               std::int64_t arrival_ns) {
  const std::uint32_t frame = detections.frame;
  detections_[frame] = {std::move(detections), source_stamp_ns, arrival_ns};
}

void FrameJoin::add_clusters(FrameClusters clusters, std::int64_t source_stamp_ns) {
  if (!options_.radar) return;
  const std::uint32_t frame = clusters.frame;
  clusters_[frame] = {std::move(clusters), source_stamp_ns};
}

void FrameJoin::add_pose(std::uint32_t frame, const EgoPose& pose) {
  if (!options_.need_pose) return;
  poses_[frame] = pose;
  if (poses_.size() > kMaxPoses) poses_.erase(poses_.begin());
}

std::optional<JoinStep> FrameJoin::next(std::int64_t now_ns,
                                        const std::function<bool(const FrameDetections&)>& accepts) {
  if (detections_.empty()) return std::nullopt;
  const auto det = detections_.begin();
  const std::uint32_t frame = det->first;
  if (!accepts(det->second.detections)) {
    JoinStep step;
    step.kind = JoinStep::Kind::kRefused;
    step.frame.detections = std::move(det->second.detections);
    clusters_.erase(frame);
    detections_.erase(det);
    ++counters_.frames_refused;
    return step;
  }
  const bool timed_out = !options_.lockstep && now_ns - det->second.arrival_ns > options_.join_timeout_ns;
  // The frame's ego pose comes with its synced frame, which may arrive after the detections: wait for it as
  // for the clusters (a later frame's pose means this one will not come).
  if (options_.need_pose && poses_.count(frame) == 0 && poses_.upper_bound(frame) == poses_.end() &&
      !timed_out) {
    return std::nullopt;
  }
  if (!options_.radar) return release(det, clusters_.end());
  if (!clusters_.empty() && clusters_.begin()->first < frame) {
    clusters_.erase(clusters_.begin());  // its detections are gone
    ++counters_.clusters_without_detections;
    JoinStep step;
    step.kind = JoinStep::Kind::kClustersWithoutDetections;
    return step;
  }
  const auto radar = clusters_.find(frame);
  if (radar != clusters_.end()) return release(det, radar);
  if (!clusters_.empty() || timed_out) {
    ++counters_.camera_only_frames;
    JoinStep step = release(det, clusters_.end());
    step.camera_only = true;
    return step;
  }
  return std::nullopt;  // wait for this frame's clusters
}

JoinStep FrameJoin::release(std::map<std::uint32_t, PendingDetections>::iterator det,
                            std::map<std::uint32_t, PendingClusters>::iterator radar) {
  JoinStep step;
  step.kind = JoinStep::Kind::kTrack;
  const std::uint32_t frame = det->first;
  step.frame.detections = std::move(det->second.detections);
  step.frame.source_stamp_ns = det->second.source_stamp_ns;
  detections_.erase(det);
  if (radar != clusters_.end()) {
    step.frame.clusters = std::move(radar->second.clusters);
    step.frame.radar_source_ns = radar->second.source_stamp_ns;
    clusters_.erase(radar);
  }
  const auto pose = poses_.find(frame);
  if (pose != poses_.end()) step.frame.pose = pose->second;
  poses_.erase(poses_.begin(), poses_.upper_bound(frame));  // this frame's and older ones are done
  ++counters_.frames_released;
  return step;
}

std::optional<SequenceEnd> FrameJoin::take_completed(std::int64_t now_ns, const TrackProgress& progress) {
  if (!end_ || !detections_.empty()) return std::nullopt;
  // Frames lost upstream never come; give them up once the input has been quiet for a while (lockstep: far
  // longer, and the caller reports it as an error).
  const bool given_up =
      now_ns - last_input_ns_ > (options_.lockstep ? options_.lockstep_stall_ns : options_.eos_grace_ns);
  // A resumed tracker never counts the frames its predecessor tracked: it is done with the announced last
  // frame.
  const bool last_frame_tracked = progress.resumed && progress.newest_sequence == end_->sequence &&
                                  progress.newest_frame >= end_->last_frame;
  if (counters_.frames_released < end_->camera_frames && !given_up && !last_frame_tracked)
    return std::nullopt;
  std::optional<SequenceEnd> done = std::move(end_);
  end_.reset();
  return done;
}

}  // namespace usvt::track
