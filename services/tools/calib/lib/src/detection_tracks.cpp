#include "usvt/calib/detection_tracks.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "usvt/geometry/iou.hpp"
#include "usvt/track/tracker.hpp"

namespace usvt::calib {

Expected<std::vector<TrackedBox>> track_detections(const std::vector<std::vector<Detection>>& detections,
                                                   const DetectionTrackingConfig& config) {
  if (!(config.frame_rate_hz > 0.0) || !(config.min_iou > 0.0) || config.min_iou > 1.0) {
    return error(StatusCode::kInvalidArgument,
                 "detection tracking: need frame_rate_hz > 0 and min_iou in (0, 1]");
  }
  track::TrackerConfig tracker_config =
      track::make_preset(track::TrackerKind::kByteTrack, track::Preset::kReference);
  tracker_config.bytetrack.frame_rate_hz = config.frame_rate_hz;
  auto tracker = track::make_tracker(tracker_config);
  if (!tracker) return tracker.status();

  std::vector<TrackedBox> out;
  std::vector<char> taken;
  for (std::size_t k = 0; k < detections.size(); ++k) {
    track::FrameInput input;
    input.frame = static_cast<std::uint32_t>(k + 1);
    input.stamp_ns =
        static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / config.frame_rate_hz));
    input.detections = detections[k];
    for (auto& d : input.detections)
      d.class_id = std::max(d.class_id, 0);
    const std::vector<TrackOutput> tracks = (*tracker)->update(input);
    // Each output, best overlap first, takes the detection it overlaps most that no other output took.
    std::vector<std::pair<double, std::pair<std::size_t, std::size_t>>> pairs;
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      const geometry::BoxTlbr a = geometry::to_tlbr(tracks[t].box);
      for (std::size_t d = 0; d < detections[k].size(); ++d) {
        const double overlap = geometry::iou_plain(a, geometry::to_tlbr(detections[k][d].box));
        if (std::isfinite(overlap) && overlap >= config.min_iou) pairs.push_back({overlap, {t, d}});
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    taken.assign(detections[k].size(), 0);
    std::vector<char> placed(tracks.size(), 0);
    for (const auto& [overlap, td] : pairs) {
      const auto [t, d] = td;
      if (placed[t] != 0 || taken[d] != 0) continue;
      placed[t] = taken[d] = 1;
      const Detection& det = detections[k][d];
      out.push_back({input.frame, static_cast<int>(tracks[t].id), det.class_id, det.score, det.box});
    }
    for (std::size_t d = 0; d < detections[k].size(); ++d) {
      const Detection& det = detections[k][d];
      if (taken[d] == 0) out.push_back({input.frame, -1, det.class_id, det.score, det.box});
    }
  }
  return out;
}

}  // namespace usvt::calib
