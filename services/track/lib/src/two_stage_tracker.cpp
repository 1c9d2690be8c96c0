// ByteTrack and BoT-SORT: the two-stage association of ByteTrack (yolox/tracker/byte_tracker.py) with the
// bookkeeping of the reference reproduced step by step (list orders, lost/removed handling, duplicate
// removal). BoT-SORT is the same pipeline with its xywh Kalman filter, camera-motion compensation and its
// thresholds.

#include <algorithm>
#include <cmath>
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
  void coast(StTrack& t, const RadarCluster& cluster);
  const RadarCluster* cluster_of(const RadarEvidence* ev) const {
    if (ev == nullptr || clusters_ == nullptr || ev->cluster_index < 0 ||
        static_cast<std::size_t>(ev->cluster_index) >= clusters_->size())
      return nullptr;
    return &(*clusters_)[static_cast<std::size_t>(ev->cluster_index)];
  }
  const RadarEvidence* evidence_of(const Det& d) const {
    if (evidence_.empty()) return nullptr;
    const RadarEvidence& ev = evidence_[static_cast<std::size_t>(d.input_index)];
    return ev.valid ? &ev : nullptr;
  }

  TrackerKind kind_;
  ByteTrackConfig params_;
  bool cmc_;
  RcmConfig rcm_;
  FusionConfig fusion_;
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
  std::vector<RadarEvidence> evidence_;                  // per input detection, this frame
  const std::vector<RadarCluster>* clusters_ = nullptr;  // this frame's, during update()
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
  if (fusion_.enabled) anchor_observe_camera(t.anchor, det.tlwh, cluster_of(ev), frame_id_, fusion_);
}

void TwoStageTracker::coast(StTrack& t, const RadarCluster& cluster) {
  const BoxTlwh box = anchor_coast_box(t.anchor, cluster, kalman_.box(t.kf.mean));
  kalman_.update(t.kf, kalman_.measure(box));
  anchor_observe_radar(t.anchor, cluster, frame_id_);
  t.frame_id = frame_id_;
  t.radar_supported = true;
  ++stats_.fusion_coast_frames;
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
  std::vector<char> taken(input.clusters.size(), 0);
  std::vector<char> free_det(input.detections.size(), 0);
  for (const Det& d : high_left)
    free_det[static_cast<std::size_t>(d.input_index)] = 1;
  for (const Det& d : low_left)
    free_det[static_cast<std::size_t>(d.input_index)] = 1;
  for (std::size_t k = 0; k < evidence_.size(); ++k)
    if (evidence_[k].valid && free_det[k] == 0 && (input.detections[k].score > params_.low_thresh))
      taken[static_cast<std::size_t>(evidence_[k].cluster_index)] = 1;
  std::vector<AnchorQuery> queries;
  for (const auto& t : asking)
    queries.push_back({kalman_.box(t->kf.mean), &t->anchor, t->radar.valid ? &t->radar : nullptr});
  const std::vector<int> found =
      match_anchor_clusters(queries, input.clusters, taken, frame_id_, rate, fusion_, rcm_);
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
    const RadarCluster& cluster = input.clusters[static_cast<std::size_t>(found[q])];
    if (fusion_.relaxed) {
      // A leftover detection explained by the same cluster, of a compatible size: the camera still sees it.
      bool matched = false;
      for (auto* list : {&high_left, &low_left}) {
        for (auto it = list->begin(); it != list->end() && !matched; ++it) {
          const RadarEvidence* ev = evidence_of(*it);
          if (ev == nullptr || ev->cluster_index != found[q] ||
              !relaxed_size_compatible(it->tlwh, queries[q].predicted, fusion_))
            continue;
          // The radar says the object is where the box is: the prediction is moved there first (the
          // displacement is the camera's, as a wave slam or a heading change), then updated.
          const BoxTlwh& p = queries[q].predicted;
          GlobalMotion shift;
          shift.valid = true;
          shift.affine = {1.0, 0.0, it->tlwh.center_x() - p.center_x(),
                          0.0, 1.0, it->tlwh.center_y() - p.center_y()};
          kalman_.apply_affine(t.kf, shift);
          absorb(t, *it, ev, false);
          activated.push_back(asking[q]);
          ++stats_.fusion_relaxed_matches;
          list->erase(it);
          matched = true;
          break;
        }
        if (matched) break;
      }
      if (matched) continue;
    }
    if (fusion_.coast) {
      coast(t, cluster);
    } else {
      rest.push_back(asking[q]);
    }
  }
  return rest;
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
  ++stats_.frames;
  bool out_of_order = false;
  const std::uint32_t previous_frame = frame_id_;
  frame_id_ = clock_.advance(frame_id_, input.frame, input.stamp_ns, out_of_order);
  if (out_of_order) ++stats_.out_of_order_frames;
  // Steps skipped (dropped frames in time base seconds) are predicted too, at most past the lost buffer.
  const std::uint32_t predict_steps =
      !seconds_ || previous_frame == 0
          ? 1U
          : std::min(frame_id_ - previous_frame, static_cast<std::uint32_t>(max_time_lost_) + 2U);
  const bool use_radar = input.radar_available && (rcm_.enabled || rcm_.stage1_radar_gate || fusion_.enabled);
  evidence_.clear();
  clusters_ = use_radar ? &input.clusters : nullptr;
  if (use_radar) {
    std::vector<BoxTlwh> boxes;
    boxes.reserve(input.detections.size());
    for (const auto& d : input.detections)
      boxes.push_back(d.box);
    evidence_ = associate_radar_evidence(boxes, input.clusters, rcm_);
  }

  std::vector<Det> dets;
  std::vector<Det> dets_second;
  for (std::size_t k = 0; k < input.detections.size(); ++k) {
    const Detection& in = input.detections[k];
    if (count_invalid(in) != 0U) {
      ++stats_.invalid_detections;
      continue;
    }
    if (class_filter_ != kAllClasses && (in.class_id < 0 ? -1 : in.class_id) != class_filter_) continue;
    Det d;
    // As the reference receives it: corners, then tlwh again.
    const geometry::BoxTlbr corners = geometry::to_tlbr(in.box);
    d.tlwh = geometry::to_tlwh(corners);
    d.tlbr = geometry::to_tlbr(d.tlwh);
    d.score = in.score;
    d.class_id = in.class_id;
    d.input_index = static_cast<int>(k);
    if (in.score > params_.high_thresh) {
      dets.push_back(d);
    } else if (in.score > params_.low_thresh && in.score < params_.high_thresh) {
      dets_second.push_back(d);
    }
  }

  std::vector<TrackPtr> activated;
  std::vector<TrackPtr> refind;
  std::vector<TrackPtr> lost_now;
  std::vector<TrackPtr> removed_now;

  if (predict_steps > 1) {
    // Lost tracks whose buffer ran out during the dropped frames are gone before this frame's matching.
    std::vector<TrackPtr> kept;
    for (const auto& t : lost_) {
      if (static_cast<std::int64_t>(frame_id_) - 1 - static_cast<std::int64_t>(t->frame_id) >
          max_time_lost_) {
        t->state = StState::kRemoved;
      } else {
        kept.push_back(t);
      }
    }
    lost_ = std::move(kept);
  }

  std::vector<TrackPtr> unconfirmed;
  std::vector<TrackPtr> tracked_confirmed;
  for (const auto& t : tracked_)
    (t->activated ? tracked_confirmed : unconfirmed).push_back(t);

  // Stage 1: confirmed and lost tracks vs high detections.
  std::vector<TrackPtr> pool = joint(tracked_confirmed, lost_);
  for (auto& t : pool)
    predict(*t, predict_steps);
  if (cmc_ && input.motion.valid) {
    for (auto& t : pool)
      kalman_.apply_affine(t->kf, input.motion);
    for (auto& t : unconfirmed)
      kalman_.apply_affine(t->kf, input.motion);
  }
  std::vector<CostEntry> costs = iou_costs(pool, dets, params_.fuse_score);
  if (rcm_.stage1_radar_gate && use_radar) {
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
  if (fusion_.enabled && fusion_.range_gate && use_radar) {
    costs.erase(std::remove_if(
                    costs.begin(), costs.end(),
                    [&](const CostEntry& e) {
                      const RadarCluster* cl = cluster_of(evidence_of(dets[static_cast<std::size_t>(e.col)]));
                      return cl != nullptr &&
                             !anchor_range_consistent(pool[static_cast<std::size_t>(e.row)]->anchor,
                                                      cl->range_m, frame_id_, params_.frame_rate_hz, fusion_);
                    }),
                costs.end());
  }
  MatchResult first = assignment_.solve(static_cast<int>(pool.size()), static_cast<int>(dets.size()), costs,
                                        params_.match_thresh);
  for (const auto& [it, id] : first.matches) {
    StTrack& t = *pool[static_cast<std::size_t>(it)];
    const Det& det = dets[static_cast<std::size_t>(id)];
    if (t.state == StState::kTracked) {
      absorb(t, det, evidence_of(det), false);
      activated.push_back(pool[static_cast<std::size_t>(it)]);
    } else {
      absorb(t, det, evidence_of(det), true);
      refind.push_back(pool[static_cast<std::size_t>(it)]);
    }
  }

  // Stage 2: remaining tracked tracks vs low detections (IoU, or RCM).
  std::vector<TrackPtr> remaining;
  for (int i : first.unmatched_rows)
    if (pool[static_cast<std::size_t>(i)]->state == StState::kTracked)
      remaining.push_back(pool[static_cast<std::size_t>(i)]);
  std::vector<CostEntry> second_costs = iou_costs(remaining, dets_second, false);
  double second_limit = params_.second_match_thresh;
  const bool rcm_now = rcm_.enabled;
  if (rcm_now) {
    for (CostEntry& e : second_costs) {
      const Det& det = dets_second[static_cast<std::size_t>(e.col)];
      const RadarEvidence* ev = evidence_of(det);
      const double radar = ev != nullptr
                               ? normalized_radar_distance(remaining[static_cast<std::size_t>(e.row)]->radar,
                                                           *ev, frame_id_, rcm_)
                               : rcm_.missing_radar_distance;
      e.cost = rcm_cost(radar, e.cost, rcm_);
    }
    second_limit = rcm_.assignment_thresh;
  }
  MatchResult second = assignment_.solve(static_cast<int>(remaining.size()),
                                         static_cast<int>(dets_second.size()), second_costs, second_limit);
  for (const auto& [it, id] : second.matches) {
    StTrack& t = *remaining[static_cast<std::size_t>(it)];
    const Det& det = dets_second[static_cast<std::size_t>(id)];
    const bool was_tracked = t.state == StState::kTracked;
    absorb(t, det, evidence_of(det), !was_tracked);
    (was_tracked ? activated : refind).push_back(remaining[static_cast<std::size_t>(it)]);
    if (rcm_now) ++stats_.rcm_matches;
  }
  std::vector<TrackPtr> unmatched_tracked;
  for (int i : second.unmatched_rows)
    unmatched_tracked.push_back(remaining[static_cast<std::size_t>(i)]);
  std::vector<Det> left;
  for (int j : first.unmatched_cols)
    left.push_back(dets[static_cast<std::size_t>(j)]);
  if (fusion_.enabled) {
    std::vector<Det> low_left;
    for (int j : second.unmatched_cols)
      low_left.push_back(dets_second[static_cast<std::size_t>(j)]);
    unmatched_tracked = fuse_unmatched(unmatched_tracked, input, left, low_left, activated);
  }
  for (const TrackPtr& t : unmatched_tracked) {
    if (t->state != StState::kLost) {
      t->state = StState::kLost;
      t->radar_supported = false;
      lost_now.push_back(t);
    }
  }

  // Unconfirmed tracks vs the high detections left.
  MatchResult third =
      assignment_.solve(static_cast<int>(unconfirmed.size()), static_cast<int>(left.size()),
                        iou_costs(unconfirmed, left, params_.fuse_score), params_.unconfirmed_match_thresh);
  for (const auto& [it, id] : third.matches) {
    const Det& det = left[static_cast<std::size_t>(id)];
    absorb(*unconfirmed[static_cast<std::size_t>(it)], det, evidence_of(det), false);
    activated.push_back(unconfirmed[static_cast<std::size_t>(it)]);
  }
  for (int i : third.unmatched_rows) {
    unconfirmed[static_cast<std::size_t>(i)]->state = StState::kRemoved;
    removed_now.push_back(unconfirmed[static_cast<std::size_t>(i)]);
  }

  // New tracks.
  for (int j : third.unmatched_cols) {
    const Det& det = left[static_cast<std::size_t>(j)];
    if (det.score < params_.new_track_thresh) continue;
    auto t = std::make_shared<StTrack>();
    t->id = ids_->next();
    t->kf = kalman_.initiate(kalman_.measure(det.tlwh));
    t->tracklet_len = 0;
    t->state = StState::kTracked;
    t->activated = frame_id_ == 1;
    t->frame_id = frame_id_;
    t->start_frame = frame_id_;
    t->score = det.score;
    t->hits = 1;
    t->votes.add(det.class_id, det.score);
    const RadarEvidence* ev = evidence_of(det);
    t->radar_supported = ev != nullptr;
    if (ev != nullptr) t->radar.update(*ev, frame_id_, rcm_);
    if (fusion_.enabled) anchor_observe_camera(t->anchor, det.tlwh, cluster_of(ev), frame_id_, fusion_);
    ++stats_.tracks_created;
    activated.push_back(t);
  }

  // Lost tracks past the buffer are removed (unless radar keeps them, when enabled).
  for (const auto& t : lost_) {
    if (static_cast<std::int64_t>(frame_id_) - static_cast<std::int64_t>(t->frame_id) > max_time_lost_) {
      if (t->state == StState::kLost && radar_keeps_alive(*t, input)) {
        ++stats_.radar_keepalive_frames;
        continue;
      }
      t->state = StState::kRemoved;
      removed_now.push_back(t);
    }
  }

  std::vector<TrackPtr> still_tracked;
  for (const auto& t : tracked_)
    if (t->state == StState::kTracked) still_tracked.push_back(t);
  tracked_ = joint(joint(still_tracked, activated), refind);
  lost_ = sub(lost_, ids_of(tracked_));
  lost_.insert(lost_.end(), lost_now.begin(), lost_now.end());
  lost_ = sub(lost_, removed_ids_);
  for (const auto& t : removed_now)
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

  // Duplicates between tracked and lost: the younger one goes.
  {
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
    std::vector<TrackPtr> keep_a;
    std::vector<TrackPtr> keep_b;
    for (std::size_t i = 0; i < tracked_.size(); ++i)
      if (!drop_a[i]) keep_a.push_back(tracked_[i]);
    for (std::size_t j = 0; j < lost_.size(); ++j)
      if (!drop_b[j]) keep_b.push_back(lost_[j]);
    tracked_ = std::move(keep_a);
    lost_ = std::move(keep_b);
  }
  // Removed ids matter only while a track with that id is still listed.
  {
    std::unordered_set<std::uint64_t> listed = ids_of(tracked_);
    for (const auto& t : lost_)
      listed.insert(t->id);
    for (auto it = removed_ids_.begin(); it != removed_ids_.end();) {
      it = listed.count(*it) != 0U ? std::next(it) : removed_ids_.erase(it);
    }
  }

  clusters_ = nullptr;
  std::vector<TrackOutput> out;
  for (const auto& t : tracked_) {
    if (!t->activated) continue;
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
    if (fusion_.enabled) anchor_fill_output(t->anchor, frame_id_, params_.frame_rate_hz, fusion_, o);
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

std::uint64_t count_invalid(const Detection& det) {
  const BoxTlwh& b = det.box;
  const bool finite = std::isfinite(b.left) && std::isfinite(b.top) && std::isfinite(b.width) &&
                      std::isfinite(b.height) && std::isfinite(det.score);
  return finite && b.width > 0.0 && b.height > 0.0 ? 0U : 1U;
}

std::unique_ptr<Tracker> make_two_stage_tracker(const TrackerConfig& config, std::shared_ptr<IdCounter> ids,
                                                int class_filter) {
  return std::make_unique<TwoStageTracker>(config, std::move(ids), class_filter);
}

}  // namespace usvt::track::detail
