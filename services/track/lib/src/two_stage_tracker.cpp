// ByteTrack and BoT-SORT: the two-stage association of ByteTrack (yolox/tracker/byte_tracker.py) with the
// bookkeeping of the reference reproduced step by step (list orders, lost/removed handling, duplicate
// removal). BoT-SORT is the same pipeline with its xywh Kalman filter, camera-motion compensation and its
// thresholds.

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "core.hpp"
#include "trackers.hpp"
#include "usvt/track/fusion.hpp"
#include "usvt/track/kalman.hpp"
#include "usvt/track/rcm.hpp"

namespace usvt::track::detail {
namespace {

enum class StState : std::uint8_t { kNew = 0, kTracked = 1, kLost = 2, kRemoved = 3 };

struct StTrack {
  std::uint64_t id = 0;
  BoxGaussian kf;
  StState state = StState::kNew;
  bool activated = false;
  double score = 0.0;
  std::uint32_t frame_id = 0;
  std::uint32_t start_frame = 0;
  std::uint32_t tracklet_len = 0;
  std::uint32_t hits = 0;
  std::uint32_t keepalive_frames = 0;
  bool radar_supported = false;  // radar evidence in the last update
  ClassVotes votes;
  RadarVelocityState radar;
  RadarAnchor anchor;
};
using TrackPtr = std::shared_ptr<StTrack>;

struct Det {
  BoxTlwh tlwh;
  geometry::BoxTlbr tlbr;
  double score = 0.0;
  int class_id = 0;
  int input_index = 0;
};

std::vector<TrackPtr> joint(const std::vector<TrackPtr>& a, const std::vector<TrackPtr>& b) {
  std::unordered_set<std::uint64_t> seen;
  std::vector<TrackPtr> out;
  out.reserve(a.size() + b.size());
  for (const auto& t : a) {
    seen.insert(t->id);
    out.push_back(t);
  }
  for (const auto& t : b) {
    if (seen.insert(t->id).second) out.push_back(t);
  }
  return out;
}

// sub_stracks: a without the ids of b, keeping a's order (the last entry wins for a repeated id, in the place
// of the first, as a Python dict does).
std::vector<TrackPtr> sub(const std::vector<TrackPtr>& a, const std::unordered_set<std::uint64_t>& b_ids) {
  std::vector<TrackPtr> out;
  std::unordered_map<std::uint64_t, std::size_t> pos;
  for (const auto& t : a) {
    if (b_ids.count(t->id) != 0U) continue;
    auto it = pos.find(t->id);
    if (it != pos.end()) {
      out[it->second] = t;
    } else {
      pos.emplace(t->id, out.size());
      out.push_back(t);
    }
  }
  return out;
}

std::unordered_set<std::uint64_t> ids_of(const std::vector<TrackPtr>& a) {
  std::unordered_set<std::uint64_t> ids;
  for (const auto& t : a)
    ids.insert(t->id);
  return ids;
}

class TwoStageTracker final : public Tracker {
 public:
  TwoStageTracker(const TrackerConfig& config, std::shared_ptr<IdCounter> ids, int class_filter)
      : kind_(config.kind),
        params_(config.kind == TrackerKind::kBotSort ? config.botsort.base : config.bytetrack),
        cmc_(config.kind == TrackerKind::kBotSort && config.botsort.camera_motion_compensation),
        rcm_(config.rcm),
        fusion_(config.fusion),
        radar_yaw_in_body_deg_(config.cmc.radar_yaw_in_body_deg),
        kalman_(config.kind == TrackerKind::kBotSort ? BoxModel::kXywh : BoxModel::kXyah),
        ids_(std::move(ids)),
        class_filter_(class_filter),
        seconds_(config.time_base == TimeBase::kSeconds),
        clock_(config.time_base == TimeBase::kSeconds, config.kind == TrackerKind::kBotSort
                                                           ? config.botsort.base.frame_rate_hz
                                                           : config.bytetrack.frame_rate_hz) {
    max_lost_tracks_ = static_cast<std::size_t>(std::max(1, config.max_lost_tracks));
    const bool seconds = config.time_base == TimeBase::kSeconds;
    max_time_lost_ = seconds ? lifetime_steps(true, 0, params_.track_buffer_s, params_.frame_rate_hz)
                             : static_cast<int>(params_.frame_rate_hz / 30.0 * params_.track_buffer_frames);
    rcm_.radar_state_max_age_frames = lifetime_steps(seconds, rcm_.radar_state_max_age_frames,
                                                     rcm_.radar_state_max_age_s, params_.frame_rate_hz);
  }

  std::vector<TrackOutput> update(const FrameInput& input) override;
  [[nodiscard]] std::vector<std::uint8_t> snapshot() const override;
  [[nodiscard]] Status restore(const std::vector<std::uint8_t>& bytes) override;
  [[nodiscard]] TrackerKind kind() const override { return kind_; }
  [[nodiscard]] const TrackerStats& stats() const override { return stats_; }
  [[nodiscard]] std::uint64_t last_id() const override { return ids_->last; }

 private:
  // The lists one update() builds, named and ordered as in the reference.
  struct Frame {
    std::vector<Det> high;              // score > high_thresh, in input order: the first association
    std::vector<Det> low;               // low_thresh < score < high_thresh: the second association
    std::vector<TrackPtr> unconfirmed;  // tracked but never activated
    std::vector<TrackPtr> activated;
    std::vector<TrackPtr> refind;
    std::vector<TrackPtr> lost_now;
    std::vector<TrackPtr> removed_now;
  };

  // The steps of update(), in their order.
  void take_detections(const FrameInput& input, Frame& f);
  void drop_lost_in_gap();
  std::vector<TrackPtr> predict_all(const FrameInput& input, std::uint32_t steps, Frame& f);
  MatchResult associate_first(const std::vector<TrackPtr>& pool, Frame& f);
  void gate_first_costs(std::vector<CostEntry>& costs, const std::vector<TrackPtr>& pool,
                        const std::vector<Det>& dets) const;
  MatchResult associate_second(const std::vector<TrackPtr>& remaining, Frame& f);
  void mark_lost(const std::vector<TrackPtr>& unmatched, Frame& f);
  std::vector<Det> associate_unconfirmed(const std::vector<Det>& high_left, Frame& f);
  void start_tracks(const std::vector<Det>& unmatched, Frame& f);
  void remove_expired_lost(const FrameInput& input, Frame& f);
  void merge_lists(const Frame& f);
  void remove_duplicates();
  void forget_removed_ids();
  [[nodiscard]] std::vector<TrackOutput> emit_outputs() const;

  // One predict per clock step since the last update() (1 in time base frames, as the reference).
  void predict(StTrack& t, std::uint32_t steps) const {
    if (t.state != StState::kTracked) {
      if (kalman_.model() == BoxModel::kXywh) t.kf.mean(kVshapeA) = 0.0;
      t.kf.mean(kVshapeB) = 0.0;
    }
    for (std::uint32_t k = 0; k < steps; ++k)
      kalman_.predict(t.kf);
  }
  [[nodiscard]] geometry::BoxTlbr tlbr(const StTrack& t) const {
    return geometry::to_tlbr(kalman_.box(t.kf.mean));
  }
  void absorb(StTrack& t, const Det& det, const RadarEvidence* ev, bool reactivate);
  std::vector<CostEntry> iou_costs(const std::vector<TrackPtr>& tracks, const std::vector<Det>& dets,
                                   bool fuse) const;
  bool radar_keeps_alive(StTrack& t, const FrameInput& input) const;
  // Fusion after the second stage: unmatched tracked tracks re-find a detection through their cluster
  // (removed from `high_left` / `low_left`), coast on it, or are held between scans; the rest are returned.
  std::vector<TrackPtr> fuse_unmatched(const std::vector<TrackPtr>& unmatched, const FrameInput& input,
                                       std::vector<Det>& high_left, std::vector<Det>& low_left,
                                       std::vector<TrackPtr>& activated);
  // Fusion, relaxed association: the first leftover detection (high, then low) explained by `cluster` and
  // of a size compatible with the prediction, taken out of its list.
  // Fusion: coasting tracks re-find a left-over high detection by IoU (fusion.refind_min_iou), taken out of
  // `high_left`; returns the others.
  std::vector<TrackPtr> refind_coasting(const std::vector<TrackPtr>& asking, std::vector<Det>& high_left,
                                        std::vector<TrackPtr>& activated);
  std::optional<Det> take_relaxed_detection(const FrameInput& input, int cluster, const StTrack& track,
                                            const BoxTlwh& predicted, std::vector<Det>& high_left,
                                            std::vector<Det>& low_left) const;
  void coast(StTrack& t, const RadarCluster& cluster);
  // The track's prediction `from` moved (translated) to be centred on `to`.
  void move_prediction(StTrack& t, const BoxTlwh& from, const BoxTlwh& to) const;
  // Fusion, radar revival (fusion.revive_max_s): lost tracks take the left-over detections that would start
  // tracks where their cluster lies in the track's world-filter gate; returns the detections not taken.
  std::vector<Det> revive_lost(const std::vector<Det>& births, Frame& f);
  // Fusion, radar-backed births: the low detections left whose cluster no detection or track claims.
  std::vector<Det> radar_backed(const FrameInput& input, const std::vector<Det>& high_left,
                                const std::vector<Det>& low_left) const;
  const RadarEvidence* evidence_of(const Det& d) const { return radar_.evidence_of(d.input_index); }

  TrackerKind kind_;
  ByteTrackConfig params_;
  bool cmc_;
  RcmConfig rcm_;
  FusionConfig fusion_;
  double radar_yaw_in_body_deg_;  // for the world-frame state
  [[nodiscard]] FusionStep fusion_step() const {
    return {frame_id_, params_.frame_rate_hz, &radar_.geometry()};
  }
  BoxKalman8 kalman_;
  std::shared_ptr<IdCounter> ids_;
  int class_filter_;
  int max_time_lost_ = 30;
  std::size_t max_lost_tracks_ = 10000;

  std::uint32_t frame_id_ = 0;
  bool seconds_;
  FrameClock clock_;
  std::vector<TrackPtr> tracked_;
  std::vector<TrackPtr> lost_;
  std::unordered_set<std::uint64_t> removed_ids_;
  TrackerStats stats_;
  LimitedAssignment assignment_;
  FrameRadar radar_;                    // this frame's radar evidence and clusters
  std::vector<char> coasted_clusters_;  // this frame's clusters a track coasted on
  std::vector<char> shared_clusters_;   // this frame's clusters explaining two detections (relaxed pairs)
};

void TwoStageTracker::absorb(StTrack& t, const Det& det, const RadarEvidence* ev, bool reactivate) {
  kalman_.update(t.kf, kalman_.measure(det.tlwh));
  if (reactivate) {
    t.tracklet_len = 0;
  } else {
    ++t.tracklet_len;
  }
  t.state = StState::kTracked;
  t.activated = true;
  t.frame_id = frame_id_;
  t.score = det.score;
  ++t.hits;
  t.keepalive_frames = 0;
  t.votes.add(det.class_id, det.score);
  t.radar_supported = ev != nullptr;
  if (ev != nullptr) t.radar.update(*ev, frame_id_, rcm_);
  if (fusion_.enabled) {
    anchor_observe_camera(t.anchor, det.tlwh, radar_.cluster_of(ev), fusion_step(), fusion_);
    if (ev != nullptr && shared_clusters_[static_cast<std::size_t>(ev->cluster_index)] != 0)
      t.anchor.shared_frame = frame_id_;
  }
}

void TwoStageTracker::move_prediction(StTrack& t, const BoxTlwh& from, const BoxTlwh& to) const {
  GlobalMotion shift;
  shift.valid = true;
  shift.affine = {1.0, 0.0, to.center_x() - from.center_x(), 0.0, 1.0, to.center_y() - from.center_y()};
  kalman_.apply_affine(t.kf, shift);
}

void TwoStageTracker::coast(StTrack& t, const RadarCluster& cluster) {
  const BoxTlwh predicted = kalman_.box(t.kf.mean);
  const BoxTlwh box = anchor_coast_box(t.anchor, cluster, predicted);
  if (coast_holds(box, predicted, fusion_) || coast_shared_held(t.anchor, fusion_step(), fusion_)) {
    ++stats_.fusion_coast_holds;
  } else {
    kalman_.update(t.kf, kalman_.measure(box));
  }
  anchor_observe_radar(t.anchor, cluster, fusion_step(), fusion_);
  t.frame_id = frame_id_;
  t.radar_supported = true;
  ++stats_.fusion_coast_frames;
}

std::vector<Det> TwoStageTracker::radar_backed(const FrameInput& input, const std::vector<Det>& high_left,
                                               const std::vector<Det>& low_left) const {
  std::vector<Det> out;
  if (!radar_.active()) return out;
  std::vector<char> free_det(input.detections.size(), 0);
  for (const Det& d : high_left)
    free_det[static_cast<std::size_t>(d.input_index)] = 1;
  for (const Det& d : low_left)
    free_det[static_cast<std::size_t>(d.input_index)] = 1;
  std::vector<char> claimed = radar_.taken_clusters(input, free_det, params_.low_thresh);
  for (const Det& d : high_left) {  // a high detection left over is born anyway: its cluster is its own
    const RadarEvidence* ev = evidence_of(d);
    if (ev != nullptr) claimed[static_cast<std::size_t>(ev->cluster_index)] = 1;
  }
  for (const Det& d : low_left) {
    if (d.score < fusion_.radar_birth_min_score) continue;
    const RadarEvidence* ev = evidence_of(d);
    const RadarCluster* cl = radar_.cluster_of(ev);
    if (cl == nullptr || cl->point_count < fusion_.min_point_count) continue;
    const auto c = static_cast<std::size_t>(ev->cluster_index);
    if (claimed[c] != 0 || (c < coasted_clusters_.size() && coasted_clusters_[c] != 0)) continue;
    claimed[c] = 1;  // one birth per cluster
    out.push_back(d);
  }
  return out;
}

std::vector<TrackPtr> TwoStageTracker::fuse_unmatched(const std::vector<TrackPtr>& unmatched,
                                                      const FrameInput& input, std::vector<Det>& high_left,
                                                      std::vector<Det>& low_left,
                                                      std::vector<TrackPtr>& activated) {
  const double rate = params_.frame_rate_hz;
  std::vector<TrackPtr> rest;
  std::vector<TrackPtr> asking;
  for (const auto& t : unmatched) {
    if (fusion_.coast_without_radar) {
      // Ablation control: held on the prediction alone while the camera gap is short.
      if (anchor_may_coast(t->anchor, frame_id_, rate, fusion_)) {
        ++stats_.fusion_coast_frames;
        continue;
      }
      rest.push_back(t);
    } else if (t->anchor.valid && anchor_may_coast(t->anchor, frame_id_, rate, fusion_)) {
      asking.push_back(t);
    } else {
      rest.push_back(t);
    }
  }
  if (fusion_.refind_min_iou > 0.0) asking = refind_coasting(asking, high_left, activated);
  if (asking.empty()) return rest;
  if (!input.radar_available) {
    // Between scans (radar slower than the camera): held on the prediction for radar_gap_s.
    for (const auto& t : asking) {
      if (anchor_may_hold(t->anchor, frame_id_, rate, fusion_)) {
        ++stats_.fusion_coast_frames;
      } else {
        rest.push_back(t);
      }
    }
    return rest;
  }
  // Clusters already explaining a matched detection are not for coasting.
  std::vector<char> free_det(input.detections.size(), 0);
  for (const Det& d : high_left)
    free_det[static_cast<std::size_t>(d.input_index)] = 1;
  for (const Det& d : low_left)
    free_det[static_cast<std::size_t>(d.input_index)] = 1;
  const std::vector<char> taken = radar_.taken_clusters(input, free_det, params_.low_thresh);
  std::vector<AnchorQuery> queries;
  for (const auto& t : asking)
    queries.push_back({kalman_.box(t->kf.mean), &t->anchor, t->radar.valid ? &t->radar : nullptr});
  const std::vector<int> found = match_anchor_clusters_detections_first(
      queries, input.clusters, taken, radar_.free_detection_clusters(input, free_det, params_.low_thresh),
      fusion_step(), fusion_, rcm_);
  for (std::size_t q = 0; q < asking.size(); ++q) {
    StTrack& t = *asking[q];
    if (found[q] < 0) {
      // A scan without the track's cluster (the radar misses small or far boats now and then): held on
      // the prediction while the last cluster is at most radar_gap_s old.
      if (fusion_.coast && anchor_may_hold(t.anchor, frame_id_, rate, fusion_)) {
        ++stats_.fusion_coast_frames;
      } else {
        rest.push_back(asking[q]);
      }
      continue;
    }
    const BoxTlwh& p = queries[q].predicted;
    const std::optional<Det> det =
        fusion_.relaxed ? take_relaxed_detection(input, found[q], t, p, high_left, low_left) : std::nullopt;
    if (det) {
      // The radar says the object is where the box is: the prediction is moved there first (the
      // displacement is the camera's, as a wave slam or a heading change), then updated.
      move_prediction(t, p, det->tlwh);
      absorb(t, *det, evidence_of(*det), false);
      activated.push_back(asking[q]);
      ++stats_.fusion_relaxed_matches;
    } else if (fusion_.coast) {
      coast(t, input.clusters[static_cast<std::size_t>(found[q])]);
      coasted_clusters_[static_cast<std::size_t>(found[q])] = 1;
    } else {
      rest.push_back(asking[q]);
    }
  }
  return rest;
}

std::vector<TrackPtr> TwoStageTracker::refind_coasting(const std::vector<TrackPtr>& asking,
                                                       std::vector<Det>& high_left,
                                                       std::vector<TrackPtr>& activated) {
  std::vector<std::size_t> coasting;  // into `asking`: tracks whose box comes from the radar
  std::vector<BoxTlwh> boxes;
  for (std::size_t q = 0; q < asking.size(); ++q) {
    if (asking[q]->anchor.coast_steps == 0) continue;
    coasting.push_back(q);
    boxes.push_back(kalman_.box(asking[q]->kf.mean));
  }
  if (coasting.empty() || high_left.empty()) return asking;
  std::vector<BoxTlwh> detections;
  for (const Det& d : high_left)
    detections.push_back(d.tlwh);
  const std::vector<int> pairs = refind_coasting_pairs(boxes, detections, fusion_);
  std::vector<char> refound(asking.size(), 0);
  std::vector<char> used(high_left.size(), 0);
  for (std::size_t i = 0; i < coasting.size(); ++i) {
    if (pairs[i] < 0) continue;
    const Det& det = high_left[static_cast<std::size_t>(pairs[i])];
    absorb(*asking[coasting[i]], det, evidence_of(det), false);
    activated.push_back(asking[coasting[i]]);
    ++stats_.fusion_relaxed_matches;
    refound[coasting[i]] = 1;
    used[static_cast<std::size_t>(pairs[i])] = 1;
  }
  std::vector<Det> left;
  for (std::size_t d = 0; d < high_left.size(); ++d)
    if (used[d] == 0) left.push_back(high_left[d]);
  high_left = std::move(left);
  std::vector<TrackPtr> rest;
  for (std::size_t q = 0; q < asking.size(); ++q)
    if (refound[q] == 0) rest.push_back(asking[q]);
  return rest;
}

std::optional<Det> TwoStageTracker::take_relaxed_detection(const FrameInput& input, int cluster,
                                                           const StTrack& track, const BoxTlwh& predicted,
                                                           std::vector<Det>& high_left,
                                                           std::vector<Det>& low_left) const {
  // A leftover detection explained by the same cluster, of a compatible size and where the track's offset
  // from its cluster puts it: the camera still sees it.
  if (!relaxed_unshared(track.anchor, fusion_step(), fusion_)) return std::nullopt;
  const RadarCluster& cl = input.clusters[static_cast<std::size_t>(cluster)];
  for (auto* list : {&high_left, &low_left}) {
    for (auto it = list->begin(); it != list->end(); ++it) {
      const RadarEvidence* ev = evidence_of(*it);
      if (ev == nullptr || ev->cluster_index != cluster ||
          !relaxed_size_compatible(it->tlwh, predicted, fusion_) ||
          !relaxed_offset_consistent(it->tlwh, predicted, track.anchor, cl, fusion_))
        continue;
      const Det det = *it;
      list->erase(it);
      return det;
    }
  }
  return std::nullopt;
}

std::vector<CostEntry> TwoStageTracker::iou_costs(const std::vector<TrackPtr>& tracks,
                                                  const std::vector<Det>& dets, bool fuse) const {
  std::vector<geometry::BoxTlbr> a(tracks.size());
  std::vector<geometry::BoxTlbr> b(dets.size());
  for (std::size_t i = 0; i < tracks.size(); ++i)
    a[i] = tlbr(*tracks[i]);
  for (std::size_t j = 0; j < dets.size(); ++j)
    b[j] = dets[j].tlbr;
  std::vector<CostEntry> entries;
  for (const auto& [i, j] : overlapping_pairs(a, b, 1.0)) {
    const double distance =
        1.0 - geometry::iou_pixel_inclusive(a[static_cast<std::size_t>(i)], b[static_cast<std::size_t>(j)]);
    double cost = distance;
    if (fuse) cost = 1.0 - (1.0 - distance) * dets[static_cast<std::size_t>(j)].score;
    entries.push_back({i, j, cost});
  }
  return entries;
}

bool TwoStageTracker::radar_keeps_alive(StTrack& t, const FrameInput& input) const {
  if (!rcm_.radar_keepalive || !input.radar_available ||
      t.keepalive_frames >= static_cast<std::uint32_t>(std::max(0, rcm_.keepalive_max_frames)))
    return false;
  const geometry::BoxTlbr predicted = tlbr(t);
  const std::uint32_t needed = kClusterVelocityValid | kClusterImageBoxValid;
  for (const RadarCluster& cl : input.clusters) {
    if ((cl.flags & needed) != needed || cl.point_count < rcm_.min_point_count) continue;
    const double overlap = geometry::iou_plain(predicted, geometry::to_tlbr(cl.image_box));
    if (!(overlap >= rcm_.keepalive_min_iou)) continue;
    RadarEvidence ev;
    ev.valid = true;
    ev.velocity_mps << cl.velocity_x_mps, cl.velocity_y_mps;
    ev.covariance << std::max(cl.velocity_cov[0], rcm_.min_velocity_std_mps * rcm_.min_velocity_std_mps),
        cl.velocity_cov[1], cl.velocity_cov[1],
        std::max(cl.velocity_cov[2], rcm_.min_velocity_std_mps * rcm_.min_velocity_std_mps);
    // Needs a radar history that agrees: a track never seen by radar is not kept on radar alone.
    const double d = radar_mahalanobis(t.radar, ev, frame_id_, rcm_);
    if (d < 0.0 || normalize_radar_distance(d, ev.degrees_of_freedom(), rcm_) > rcm_.theta_rcm) continue;
    ++t.keepalive_frames;
    t.radar.update(ev, frame_id_, rcm_);
    return true;
  }
  return false;
}

std::vector<TrackOutput> TwoStageTracker::update(const FrameInput& input) {
  const std::uint32_t previous_frame = begin_frame(clock_, frame_id_, input, stats_);
  // Steps skipped (dropped frames in time base seconds) are predicted too, at most past the lost buffer.
  const std::uint32_t predict_steps =
      !seconds_ || previous_frame == 0
          ? 1U
          : std::min(frame_id_ - previous_frame, static_cast<std::uint32_t>(max_time_lost_) + 2U);
  Frame f;
  take_detections(input, f);
  if (predict_steps > 1) drop_lost_in_gap();

  // Stage 1: confirmed and lost tracks vs high detections.
  const std::vector<TrackPtr> pool = predict_all(input, predict_steps, f);
  const MatchResult first = associate_first(pool, f);

  // Stage 2: remaining tracked tracks vs low detections (IoU, or RCM).
  std::vector<TrackPtr> remaining;
  for (int i : first.unmatched_rows)
    if (pool[static_cast<std::size_t>(i)]->state == StState::kTracked)
      remaining.push_back(pool[static_cast<std::size_t>(i)]);
  const MatchResult second = associate_second(remaining, f);
  std::vector<TrackPtr> unmatched_tracked = pick(remaining, second.unmatched_rows);
  std::vector<Det> left = pick(f.high, first.unmatched_cols);
  if (fusion_.enabled) {
    std::vector<Det> low_left = pick(f.low, second.unmatched_cols);
    coasted_clusters_.assign(input.clusters.size(), 0);
    unmatched_tracked = fuse_unmatched(unmatched_tracked, input, left, low_left, f.activated);
    // Radar-backed low detections join the high ones left: they confirm young tracks and start new ones.
    if (fusion_.radar_births)
      for (Det& d : radar_backed(input, left, low_left))
        left.push_back(std::move(d));
  }
  mark_lost(unmatched_tracked, f);

  // Unconfirmed tracks vs the high detections left, then new tracks from what is still left.
  std::vector<Det> births = associate_unconfirmed(left, f);
  if (fusion_.enabled && fusion_.revive_max_s > 0.0) births = revive_lost(births, f);
  start_tracks(births, f);

  remove_expired_lost(input, f);
  merge_lists(f);
  remove_duplicates();
  forget_removed_ids();
  radar_.end();
  return emit_outputs();
}

void TwoStageTracker::take_detections(const FrameInput& input, Frame& f) {
  radar_.begin(input, rcm_.enabled || rcm_.stage1_radar_gate || fusion_.enabled, rcm_,
               fusion_.enabled ? std::optional<double>(radar_yaw_in_body_deg_) : std::nullopt);
  if (fusion_.enabled) shared_clusters_ = radar_.shared_clusters(input, params_.low_thresh);
  const ScoreSplit split = split_by_score(input.detections, class_filter_, params_.high_thresh,
                                          params_.low_thresh, stats_.invalid_detections);
  auto make = [&input](int k) {
    const Detection& in = input.detections[static_cast<std::size_t>(k)];
    Det d;
    // As the reference receives it: corners, then tlwh again.
    const geometry::BoxTlbr corners = geometry::to_tlbr(in.box);
    d.tlwh = geometry::to_tlwh(corners);
    d.tlbr = geometry::to_tlbr(d.tlwh);
    d.score = in.score;
    d.class_id = in.class_id;
    d.input_index = k;
    return d;
  };
  for (int k : split.high)
    f.high.push_back(make(k));
  for (int k : split.low)
    f.low.push_back(make(k));
}

void TwoStageTracker::drop_lost_in_gap() {
  // Lost tracks whose buffer ran out during the dropped frames are gone before this frame's matching.
  auto expired = [this](const TrackPtr& t) {
    return static_cast<std::int64_t>(frame_id_) - 1 - static_cast<std::int64_t>(t->frame_id) >
               max_time_lost_ &&
           !(fusion_.enabled && anchor_revivable(t->anchor, fusion_step(), fusion_));
  };
  for (const auto& t : lost_)
    if (expired(t)) t->state = StState::kRemoved;
  lost_.erase(std::remove_if(lost_.begin(), lost_.end(), expired), lost_.end());
}

std::vector<TrackPtr> TwoStageTracker::predict_all(const FrameInput& input, std::uint32_t steps, Frame& f) {
  std::vector<TrackPtr> tracked_confirmed;
  for (const auto& t : tracked_)
    (t->activated ? tracked_confirmed : f.unconfirmed).push_back(t);
  // Unconfirmed tracks are not predicted (as the reference), but camera motion moves them too.
  std::vector<TrackPtr> pool = joint(tracked_confirmed, lost_);
  for (auto& t : pool)
    predict(*t, steps);
  if (cmc_ && input.motion.valid) {
    for (auto& t : pool)
      kalman_.apply_affine(t->kf, input.motion);
    for (auto& t : f.unconfirmed)
      kalman_.apply_affine(t->kf, input.motion);
  }
  return pool;
}

MatchResult TwoStageTracker::associate_first(const std::vector<TrackPtr>& pool, Frame& f) {
  std::vector<CostEntry> costs = iou_costs(pool, f.high, params_.fuse_score);
  gate_first_costs(costs, pool, f.high);
  MatchResult first = assignment_.solve(static_cast<int>(pool.size()), static_cast<int>(f.high.size()), costs,
                                        params_.match_thresh);
  for (const auto& [it, id] : first.matches) {
    StTrack& t = *pool[static_cast<std::size_t>(it)];
    const Det& det = f.high[static_cast<std::size_t>(id)];
    if (t.state == StState::kTracked) {
      absorb(t, det, evidence_of(det), false);
      f.activated.push_back(pool[static_cast<std::size_t>(it)]);
    } else {
      absorb(t, det, evidence_of(det), true);
      f.refind.push_back(pool[static_cast<std::size_t>(it)]);
    }
  }
  return first;
}

void TwoStageTracker::gate_first_costs(std::vector<CostEntry>& costs, const std::vector<TrackPtr>& pool,
                                       const std::vector<Det>& dets) const {
  if (rcm_.stage1_radar_gate && radar_.active()) {
    costs.erase(std::remove_if(costs.begin(), costs.end(),
                               [&](const CostEntry& e) {
                                 const RadarEvidence* ev = evidence_of(dets[static_cast<std::size_t>(e.col)]);
                                 if (ev == nullptr) return false;
                                 const double d = radar_mahalanobis(
                                     pool[static_cast<std::size_t>(e.row)]->radar, *ev, frame_id_, rcm_);
                                 return d >= 0.0 && normalize_radar_distance(d, ev->degrees_of_freedom(),
                                                                             rcm_) > rcm_.stage1_gate;
                               }),
                costs.end());
  }
  if (fusion_.enabled && fusion_.range_gate && radar_.active()) {
    costs.erase(std::remove_if(costs.begin(), costs.end(),
                               [&](const CostEntry& e) {
                                 const RadarCluster* cl =
                                     radar_.cluster_of(evidence_of(dets[static_cast<std::size_t>(e.col)]));
                                 return cl != nullptr &&
                                        !anchor_range_consistent(
                                            pool[static_cast<std::size_t>(e.row)]->anchor, cl->range_m,
                                            frame_id_, params_.frame_rate_hz, fusion_);
                               }),
                costs.end());
  }
}

MatchResult TwoStageTracker::associate_second(const std::vector<TrackPtr>& remaining, Frame& f) {
  std::vector<CostEntry> costs = iou_costs(remaining, f.low, false);
  double limit = params_.second_match_thresh;
  if (rcm_.enabled) {
    for (CostEntry& e : costs) {
      const RadarEvidence* ev = evidence_of(f.low[static_cast<std::size_t>(e.col)]);
      const double radar = ev != nullptr
                               ? normalized_radar_distance(remaining[static_cast<std::size_t>(e.row)]->radar,
                                                           *ev, frame_id_, rcm_)
                               : rcm_.missing_radar_distance;
      e.cost = rcm_cost(radar, e.cost, rcm_);
    }
    limit = rcm_.assignment_thresh;
  }
  MatchResult second =
      assignment_.solve(static_cast<int>(remaining.size()), static_cast<int>(f.low.size()), costs, limit);
  for (const auto& [it, id] : second.matches) {
    StTrack& t = *remaining[static_cast<std::size_t>(it)];
    const Det& det = f.low[static_cast<std::size_t>(id)];
    const bool was_tracked = t.state == StState::kTracked;
    absorb(t, det, evidence_of(det), !was_tracked);
    (was_tracked ? f.activated : f.refind).push_back(remaining[static_cast<std::size_t>(it)]);
    if (rcm_.enabled) ++stats_.rcm_matches;
  }
  return second;
}

void TwoStageTracker::mark_lost(const std::vector<TrackPtr>& unmatched, Frame& f) {
  for (const TrackPtr& t : unmatched) {
    if (t->state != StState::kLost) {
      t->state = StState::kLost;
      t->radar_supported = false;
      f.lost_now.push_back(t);
    }
  }
}

std::vector<Det> TwoStageTracker::associate_unconfirmed(const std::vector<Det>& high_left, Frame& f) {
  const MatchResult third = assignment_.solve(
      static_cast<int>(f.unconfirmed.size()), static_cast<int>(high_left.size()),
      iou_costs(f.unconfirmed, high_left, params_.fuse_score), params_.unconfirmed_match_thresh);
  for (const auto& [it, id] : third.matches) {
    const Det& det = high_left[static_cast<std::size_t>(id)];
    absorb(*f.unconfirmed[static_cast<std::size_t>(it)], det, evidence_of(det), false);
    f.activated.push_back(f.unconfirmed[static_cast<std::size_t>(it)]);
  }
  for (int i : third.unmatched_rows) {
    f.unconfirmed[static_cast<std::size_t>(i)]->state = StState::kRemoved;
    f.removed_now.push_back(f.unconfirmed[static_cast<std::size_t>(i)]);
  }
  return pick(high_left, third.unmatched_cols);
}

std::vector<Det> TwoStageTracker::revive_lost(const std::vector<Det>& births, Frame& f) {
  std::vector<TrackPtr> lost;
  std::vector<ReviveQuery> queries;
  for (const TrackPtr& t : lost_) {
    if (t->state != StState::kLost) continue;
    lost.push_back(t);
    queries.push_back({&t->anchor});
  }
  std::vector<std::size_t> eligible;  // into `births`: those that would start a track
  std::vector<ReviveCandidate> candidates;
  for (std::size_t d = 0; d < births.size(); ++d) {
    if (births[d].score < params_.new_track_thresh) continue;
    eligible.push_back(d);
    candidates.push_back({births[d].tlwh, radar_.cluster_of(evidence_of(births[d]))});
  }
  if (queries.empty() || candidates.empty()) return births;
  const std::vector<int> pairs = revive_lost_pairs(queries, candidates, fusion_step(), fusion_);
  std::vector<char> taken(births.size(), 0);
  for (std::size_t q = 0; q < lost.size(); ++q) {
    if (pairs[q] < 0) continue;
    const Det& det = births[eligible[static_cast<std::size_t>(pairs[q])]];
    StTrack& t = *lost[q];
    // As a relaxed pair: the prediction is moved to the detection (it drifted while lost), then updated.
    move_prediction(t, kalman_.box(t.kf.mean), det.tlwh);
    absorb(t, det, evidence_of(det), true);
    f.refind.push_back(lost[q]);
    taken[eligible[static_cast<std::size_t>(pairs[q])]] = 1;
    ++stats_.fusion_revivals;
  }
  std::vector<Det> rest;
  for (std::size_t d = 0; d < births.size(); ++d)
    if (taken[d] == 0) rest.push_back(births[d]);
  return rest;
}

void TwoStageTracker::start_tracks(const std::vector<Det>& unmatched, Frame& f) {
  for (const Det& det : unmatched) {
    if (det.score < params_.new_track_thresh) continue;
    auto t = std::make_shared<StTrack>();
    t->id = ids_->next();
    t->kf = kalman_.initiate(kalman_.measure(det.tlwh));
    t->tracklet_len = 0;
    t->state = StState::kTracked;
    t->activated = frame_id_ == 1;  // only frame-1 tracks are activated at birth, as in the reference
    t->frame_id = frame_id_;
    t->start_frame = frame_id_;
    t->score = det.score;
    t->hits = 1;
    t->votes.add(det.class_id, det.score);
    const RadarEvidence* ev = evidence_of(det);
    t->radar_supported = ev != nullptr;
    if (ev != nullptr) t->radar.update(*ev, frame_id_, rcm_);
    if (fusion_.enabled)
      anchor_observe_camera(t->anchor, det.tlwh, radar_.cluster_of(ev), fusion_step(), fusion_);
    ++stats_.tracks_created;
    f.activated.push_back(t);
  }
}

void TwoStageTracker::remove_expired_lost(const FrameInput& input, Frame& f) {
  // Lost tracks past the buffer are removed (unless radar keeps them, when enabled).
  for (const auto& t : lost_) {
    if (static_cast<std::int64_t>(frame_id_) - static_cast<std::int64_t>(t->frame_id) > max_time_lost_) {
      if (t->state == StState::kLost && radar_keeps_alive(*t, input)) {
        ++stats_.radar_keepalive_frames;
        continue;
      }
      if (t->state == StState::kLost && fusion_.enabled &&
          anchor_revivable(t->anchor, fusion_step(), fusion_))
        continue;  // kept for a radar revival (fusion.revive_max_s)
      t->state = StState::kRemoved;
      f.removed_now.push_back(t);
    }
  }
}

void TwoStageTracker::merge_lists(const Frame& f) {
  // The reference's list bookkeeping: the removed list is subtracted from the lost one before this frame's
  // removals join it, so a removed lost track stays listed one frame more.
  std::vector<TrackPtr> still_tracked;
  std::copy_if(tracked_.begin(), tracked_.end(), std::back_inserter(still_tracked),
               [](const TrackPtr& t) { return t->state == StState::kTracked; });
  tracked_ = joint(joint(still_tracked, f.activated), f.refind);
  lost_ = sub(lost_, ids_of(tracked_));
  lost_.insert(lost_.end(), f.lost_now.begin(), f.lost_now.end());
  lost_ = sub(lost_, removed_ids_);
  for (const auto& t : f.removed_now)
    removed_ids_.insert(t->id);
  if (lost_.size() > max_lost_tracks_) {
    // Bounded: the tracks lost longest go first (the list is in the order tracks were lost).
    std::stable_sort(lost_.begin(), lost_.end(),
                     [](const TrackPtr& x, const TrackPtr& y) { return x->frame_id > y->frame_id; });
    for (std::size_t k = max_lost_tracks_; k < lost_.size(); ++k)
      lost_[k]->state = StState::kRemoved;
    lost_.resize(max_lost_tracks_);
    ++stats_.capped_frames;
  }
}

void TwoStageTracker::remove_duplicates() {
  // Duplicates between tracked and lost: the younger one goes.
  std::vector<geometry::BoxTlbr> a(tracked_.size());
  std::vector<geometry::BoxTlbr> b(lost_.size());
  for (std::size_t i = 0; i < tracked_.size(); ++i)
    a[i] = tlbr(*tracked_[i]);
  for (std::size_t j = 0; j < lost_.size(); ++j)
    b[j] = tlbr(*lost_[j]);
  std::vector<char> drop_a(a.size(), 0);
  std::vector<char> drop_b(b.size(), 0);
  for (const auto& [p, q] : overlapping_pairs(a, b, 1.0)) {
    const double distance =
        1.0 - geometry::iou_pixel_inclusive(a[static_cast<std::size_t>(p)], b[static_cast<std::size_t>(q)]);
    if (!(distance < params_.duplicate_iou_distance)) continue;
    const StTrack& tp = *tracked_[static_cast<std::size_t>(p)];
    const StTrack& tq = *lost_[static_cast<std::size_t>(q)];
    // Overlapping boxes at ranges the radar tells apart are two objects, not one tracked twice.
    if (fusion_.enabled && fusion_.range_gate && tp.anchor.valid && tp.anchor.radar_frame == frame_id_ &&
        !anchor_range_consistent(tq.anchor, tp.anchor.range_m, frame_id_, params_.frame_rate_hz, fusion_))
      continue;
    const auto time_p = static_cast<std::int64_t>(tp.frame_id) - static_cast<std::int64_t>(tp.start_frame);
    const auto time_q = static_cast<std::int64_t>(tq.frame_id) - static_cast<std::int64_t>(tq.start_frame);
    if (time_p > time_q) {
      drop_b[static_cast<std::size_t>(q)] = 1;
    } else {
      drop_a[static_cast<std::size_t>(p)] = 1;
    }
  }
  erase_flagged(tracked_, drop_a);
  erase_flagged(lost_, drop_b);
}

void TwoStageTracker::forget_removed_ids() {
  // Removed ids matter only while a track with that id is still listed.
  std::unordered_set<std::uint64_t> listed = ids_of(tracked_);
  for (const auto& t : lost_)
    listed.insert(t->id);
  for (auto it = removed_ids_.begin(); it != removed_ids_.end();) {
    it = listed.count(*it) != 0U ? std::next(it) : removed_ids_.erase(it);
  }
}

std::vector<TrackOutput> TwoStageTracker::emit_outputs() const {
  // Activated tracked tracks, in list order, with the box from the Kalman mean.
  std::vector<TrackOutput> out;
  for (const auto& t : tracked_) {
    if (!t->activated) continue;
    if (fusion_.enabled && anchor_hidden(t->anchor, frame_id_, params_.frame_rate_hz, fusion_)) continue;
    TrackOutput o;
    o.id = t->id;
    o.class_id = class_filter_ != kAllClasses ? class_filter_ : t->votes.best();
    o.box = kalman_.box(t->kf.mean);
    o.score = t->score;
    o.velocity_u_pxps = t->kf.mean(kVcx) * params_.frame_rate_hz;
    o.velocity_v_pxps = t->kf.mean(kVcy) * params_.frame_rate_hz;
    if (t->radar.valid) {
      o.radar_velocity_x_mps = t->radar.velocity_mps.x();
      o.radar_velocity_y_mps = t->radar.velocity_mps.y();
    }
    o.state = TrackState::kTracked;
    o.radar_supported = t->radar_supported;
    o.age_frames = frame_id_ - t->start_frame;
    o.hits = t->hits;
    if (fusion_.enabled) anchor_fill_output(t->anchor, fusion_step(), fusion_, o);
    out.push_back(o);
  }
  return out;
}

void write_track(ByteWriter& w, const StTrack& t) {
  w.put(t.id);
  w.put_matrix(t.kf.mean);
  w.put_matrix(t.kf.covariance);
  w.put(static_cast<std::uint8_t>(t.state));
  w.put(static_cast<std::uint8_t>(t.activated));
  w.put(t.score);
  w.put(t.frame_id);
  w.put(t.start_frame);
  w.put(t.tracklet_len);
  w.put(t.hits);
  w.put(t.keepalive_frames);
  w.put(static_cast<std::uint8_t>(t.radar_supported));
  write_votes(w, t.votes);
  w.put(static_cast<std::uint8_t>(t.radar.valid));
  w.put_matrix(t.radar.velocity_mps);
  w.put_matrix(t.radar.covariance);
  w.put(t.radar.last_update_frame);
  w.put(t.radar.updates);
  write_anchor(w, t.anchor);
}

bool read_track(ByteReader& r, StTrack& t) {
  std::uint8_t state = 0, activated = 0, supported = 0, radar_valid = 0;
  bool ok = r.get(t.id) && r.get_matrix(t.kf.mean) && r.get_matrix(t.kf.covariance) && r.get(state) &&
            r.get(activated) && r.get(t.score) && r.get(t.frame_id) && r.get(t.start_frame) &&
            r.get(t.tracklet_len) && r.get(t.hits) && r.get(t.keepalive_frames) && r.get(supported) &&
            read_votes(r, t.votes) && r.get(radar_valid) && r.get_matrix(t.radar.velocity_mps) &&
            r.get_matrix(t.radar.covariance) && r.get(t.radar.last_update_frame) && r.get(t.radar.updates) &&
            read_anchor(r, t.anchor);
  if (!ok || state > 3) return false;
  t.state = static_cast<StState>(state);
  t.activated = activated != 0;
  t.radar_supported = supported != 0;
  t.radar.valid = radar_valid != 0;
  return true;
}

std::vector<std::uint8_t> TwoStageTracker::snapshot() const {
  ByteWriter w;
  w.put(kSnapshotMagic);
  w.put(kSnapshotVersion);
  w.put(static_cast<std::uint32_t>(kind_));
  w.put(static_cast<std::int32_t>(class_filter_));
  w.put(frame_id_);
  w.put(ids_->last);
  w.put(stats_);
  for (const auto* list : {&tracked_, &lost_}) {
    w.put(static_cast<std::uint32_t>(list->size()));
    for (const auto& t : *list)
      write_track(w, *t);
  }
  w.put(static_cast<std::uint32_t>(removed_ids_.size()));
  for (std::uint64_t id : removed_ids_)
    w.put(id);
  return w.take();
}

Status TwoStageTracker::restore(const std::vector<std::uint8_t>& bytes) {
  ByteReader r(bytes);
  std::uint32_t magic = 0, version = 0, kind = 0;
  std::int32_t class_filter = 0;
  std::uint32_t frame = 0;
  std::uint64_t last = 0;
  TrackerStats stats;
  if (!r.get(magic) || magic != kSnapshotMagic) return snapshot_error("not a tracker snapshot (bad magic)");
  if (!r.get(version) || version != kSnapshotVersion) return snapshot_error("unsupported version");
  if (!r.get(kind) || kind != static_cast<std::uint32_t>(kind_))
    return snapshot_error(std::string("written by another tracker kind, this one is ") + to_string(kind_));
  if (!r.get(class_filter) || class_filter != class_filter_)
    return snapshot_error("class of the sub-tracker differs");
  if (!r.get(frame) || !r.get(last) || !r.get(stats)) return snapshot_error("truncated header");
  std::vector<TrackPtr> lists[2];
  for (auto& list : lists) {
    std::uint32_t n = 0;
    if (!r.get_count(n, 64)) return snapshot_error("truncated track list");
    for (std::uint32_t k = 0; k < n; ++k) {
      auto t = std::make_shared<StTrack>();
      if (!read_track(r, *t)) return snapshot_error("truncated or corrupt track");
      if (t->id > last) return snapshot_error("track id above the id counter");
      list.push_back(t);
    }
  }
  std::uint32_t n_removed = 0;
  if (!r.get_count(n_removed, 8)) return snapshot_error("truncated removed ids");
  std::unordered_set<std::uint64_t> removed;
  for (std::uint32_t k = 0; k < n_removed; ++k) {
    std::uint64_t id = 0;
    if (!r.get(id)) return snapshot_error("truncated removed ids");
    removed.insert(id);
  }
  if (!r.at_end()) return snapshot_error("trailing bytes");
  frame_id_ = frame;
  ids_->last = std::max(ids_->last, last);
  stats_ = stats;
  tracked_ = std::move(lists[0]);
  lost_ = std::move(lists[1]);
  removed_ids_ = std::move(removed);
  return Status::ok();
}

}  // namespace

std::unique_ptr<Tracker> make_two_stage_tracker(const TrackerConfig& config, std::shared_ptr<IdCounter> ids,
                                                int class_filter) {
  return std::make_unique<TwoStageTracker>(config, std::move(ids), class_filter);
}

}  // namespace usvt::track::detail
