// OC-SORT (trackers/ocsort_tracker/ocsort.py, association.py, kalmanfilter.py of noahcao/OC_SORT) with its
// bookkeeping reproduced step by step: velocity direction consistency, the optional BYTE stage,
// observation-centric recovery against last observations, observation-centric re-update (in SortKalman) and
// its output rule.

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>

#include "core.hpp"
#include "trackers.hpp"
#include "usvt/track/fusion.hpp"
#include "usvt/track/kalman.hpp"
#include "usvt/track/rcm.hpp"

namespace usvt::track::detail {
namespace {

// An observation as the reference keeps it: a corner box and its detection score; kNoObservation before the
// first one.
using Obs = std::array<double, 5>;
enum ObsField : std::size_t { kObsX1 = 0, kObsY1 = 1, kObsX2 = 2, kObsY2 = 3, kObsScore = 4 };
constexpr Obs kNoObservation{-1.0, -1.0, -1.0, -1.0, -1.0};
constexpr double kPi = 3.14159265358979323846;

inline double obs_score(const Obs& o) {
  return o[kObsScore];
}
inline double obs_center_x(const Obs& o) {
  return (o[kObsX1] + o[kObsX2]) / 2.0;
}
inline double obs_center_y(const Obs& o) {
  return (o[kObsY1] + o[kObsY2]) / 2.0;
}
// The reference's `observation.sum()`, score included.
double sum(const Obs& o) {
  return o[kObsX1] + o[kObsY1] + o[kObsX2] + o[kObsY2] + o[kObsScore];
}
// The reference's `last_observation.sum() >= 0`: false for kNoObservation, and also for a box with negative
// coordinates (as in the reference).
inline bool observed(const Obs& o) {
  return sum(o) >= 0.0;
}
geometry::BoxTlbr corners(const Obs& o) {
  return {o[kObsX1], o[kObsY1], o[kObsX2], o[kObsY2]};
}
Obs make_obs(const geometry::BoxTlbr& b, double score) {
  return {b.x1, b.y1, b.x2, b.y2, score};
}

using Direction = std::array<double, 2>;  // (dy, dx)

template <int M>
struct SortTrack {
  std::uint64_t id = 0;
  SortKalman<M> kf;
  int time_since_update = 0;
  int hits = 0;
  int hit_streak = 0;
  int age = 0;
  Obs last_observation = kNoObservation;
  std::map<int, Obs> observations;  // by age; only the ones the reference can still look up are kept
  bool has_velocity = false;
  double velocity_y = 0.0;  // unit direction (dy, dx) of the last motion
  double velocity_x = 0.0;
  std::uint32_t start_frame = 0;
  double score = 0.0;
  bool radar_supported = false;
  bool merged = false;  // fusion: its detection went to a coasting tracker; removed at the end of the update
  ClassVotes votes;
  RadarVelocityState radar;
  RadarAnchor anchor;
  // Hybrid-SORT: detection confidence of the last two observations, and the summed corner directions
  // (left-top, x1/y2, x2/y1, right-bottom).
  double confidence = 0.0;
  bool has_confidence_pre = false;
  double confidence_pre = 0.0;
  bool has_corner_velocity = false;
  std::array<Direction, 4> corner_velocity{};
};

// The four corners Hybrid-SORT follows, as (x, y) of a corner box.
inline std::array<double, 2> corner(const Obs& o, int k) {
  switch (k) {
    case 0:
      return {o[kObsX1], o[kObsY1]};
    case 1:
      return {o[kObsX1], o[kObsY2]};
    case 2:
      return {o[kObsX2], o[kObsY1]};
    default:
      return {o[kObsX2], o[kObsY2]};
  }
}

inline Direction direction(double x1, double y1, double x2, double y2) {
  const double norm = std::sqrt((y2 - y1) * (y2 - y1) + (x2 - x1) * (x2 - x1)) + 1e-6;
  return {(y2 - y1) / norm, (x2 - x1) / norm};
}

// (pi/2 - angle between the track's direction and the direction to the detection) / pi.
inline double direction_consistency(const Direction& velocity, const Direction& to_det) {
  const double cosine = std::clamp(velocity[1] * to_det[1] + velocity[0] * to_det[0], -1.0, 1.0);
  return (kPi / 2.0 - std::abs(std::acos(cosine))) / kPi;
}

template <int M>
class SortTracker final : public Tracker {
 public:
  SortTracker(const TrackerConfig& config, std::shared_ptr<IdCounter> ids, int class_filter)
      : kind_(config.kind),
        params_(config.kind == TrackerKind::kHybridSort ? config.hybridsort.base : config.ocsort),
        hybrid_(config.hybridsort),
        rcm_(config.rcm),
        fusion_(config.fusion),
        radar_yaw_in_body_deg_(config.cmc.radar_yaw_in_body_deg),
        ids_(std::move(ids)),
        class_filter_(class_filter),
        seconds_(config.time_base == TimeBase::kSeconds),
        clock_(seconds_, params_.frame_rate_hz) {
    max_tracks_ = static_cast<std::size_t>(std::max(1, config.max_tracks));
    max_age_ = lifetime_steps(seconds_, params_.max_age_frames, params_.max_age_s, params_.frame_rate_hz);
    rcm_.radar_state_max_age_frames = lifetime_steps(seconds_, rcm_.radar_state_max_age_frames,
                                                     rcm_.radar_state_max_age_s, params_.frame_rate_hz);
  }

  std::vector<TrackOutput> update(const FrameInput& input) override;
  [[nodiscard]] std::vector<std::uint8_t> snapshot() const override;
  [[nodiscard]] Status restore(const std::vector<std::uint8_t>& bytes) override;
  [[nodiscard]] TrackerKind kind() const override { return kind_; }
  [[nodiscard]] const TrackerStats& stats() const override { return stats_; }
  [[nodiscard]] std::uint64_t last_id() const override { return ids_->last; }

 private:
  struct Det {
    Obs obs;
    int class_id = 0;
    int input_index = 0;
  };
  static constexpr bool kHybrid = M == 5;
  static constexpr int kAreaVelocity = M + kSortArea;
  using Track = SortTrack<M>;
  // What one update() builds, named as in the reference: the detections split by score, the predictions
  // and the associations so far.
  struct Frame {
    std::vector<Det> high;                     // score > det_thresh, in input order (dets)
    std::vector<Det> low;                      // low_thresh < score < det_thresh (dets_second, BYTE)
    std::vector<geometry::BoxTlbr> trks;       // predicted box of each tracker
    std::vector<double> kalman_score;          // Hybrid-SORT: predicted confidence (first stage TCM)
    std::vector<double> simple_score;          // Hybrid-SORT: extrapolated confidence (BYTE stage TCM)
    std::vector<std::pair<int, int>> matches;  // first association: (high det, tracker)
    std::vector<int> unmatched_dets;           // into `high`, in the reference's order
    std::vector<int> unmatched_trks;
    std::vector<char> low_used;  // by low detection: matched in the BYTE stage (or re-found by fusion)
  };
  // What the first association knows of a tracker: its previous observation (delta_t back) and direction.
  struct TrackCue {
    Obs prev;
    double valid = 0.0;
    double pcx = 0.0, pcy = 0.0;
    Direction velocity{0.0, 0.0};
  };

  // The steps of update(), in their order.
  void take_detections(const FrameInput& input, Frame& f);
  void predict_all(int skipped_steps, Frame& f);
  void associate_first(Frame& f);
  void byte_stage(Frame& f);
  // Fusion, radar-backed births: low detections left whose cluster no detection or track claims join the
  // high detections left (they start trackers).
  void add_radar_backed(const FrameInput& input, Frame& f);
  void recover_by_observation(Frame& f);
  void mark_unmatched(const Frame& f);
  void cap_tracks(std::size_t births);
  void start_tracks(const Frame& f);
  [[nodiscard]] std::vector<TrackOutput> emit_outputs() const;
  void remove_expired();

  // KalmanBoxTracker.predict(), after `skipped_steps` frames without observation (dropped frames).
  void predict(Track& t, int skipped_steps) const;
  // First association: the cues, the cost of a (det, tracker) pair, the assignment, and its split into
  // matches and unmatched detections / trackers.
  [[nodiscard]] std::vector<TrackCue> track_cues() const;
  double first_cost(const Frame& f, const std::vector<TrackCue>& cues, int d, int t, double& iou_out) const;
  std::vector<std::pair<int, int>> solve_first(const Frame& f, const std::vector<TrackCue>& cues);
  void split_first_matches(const std::vector<std::pair<int, int>>& matched, Frame& f) const;

  // (cx, cy, s, r), or (cx, cy, s, c, r) with the detection confidence for Hybrid-SORT.
  static typename SortKalman<M>::Meas measurement(const Obs& o) {
    const Vector4 z = sort_measurement(o[kObsX1], o[kObsY1], o[kObsX2], o[kObsY2]);
    typename SortKalman<M>::Meas m;
    if constexpr (kHybrid) {
      m << z(0), z(1), z(2), obs_score(o), z(3);
    } else {
      m = z;
    }
    return m;
  }
  // KalmanBoxTracker.update(bbox): a camera observation; `camera` false: a radar-placed box (coasting), no
  // class vote or radar evidence.
  void observe(Track& t, const Det& det, bool camera = true);
  // Fusion after the BYTE and recovery stages (docs/fusion.md): unmatched trackers re-find a detection
  // through their cluster (taken out of `f.unmatched_dets` / marked in `f.low_used`), coast on the cluster,
  // or are held between scans; returns the trackers left unmatched.
  std::vector<int> fuse_unmatched(const FrameInput& input, Frame& f);
  // Fusion: the young trackers matched in the first association (det, tracker) that may give their
  // detection up; their detections are marked free.
  std::vector<std::pair<int, int>> young_matches(const Frame& f, std::vector<char>& free_det) const;
  // Fusion, relaxed association: a detection explained by `cluster` of a size compatible with the
  // prediction, from the unmatched high ones, the unused low ones, then the young trackers' (merged away).
  const Det* take_relaxed_detection(const RadarCluster& cl, int cluster, const RadarAnchor& anchor,
                                    const BoxTlwh& predicted, Frame& f,
                                    const std::vector<std::pair<int, int>>& young);
  // Fusion: coasting trackers among `asking` re-find a detection by IoU (fusion.refind_min_iou) from the
  // unmatched high ones and the young trackers' (merged away); returns the others.
  std::vector<int> refind_coasting(const std::vector<int>& asking, Frame& f,
                                   const std::vector<std::pair<int, int>>& young);
  // Fusion, radar revival (fusion.revive_max_s): unmatched trackers take the detections that would start
  // trackers where their cluster lies in the tracker's world-filter gate (out of `f.unmatched_dets` and
  // `f.unmatched_trks`).
  void revive_lost(Frame& f);
  // The tracker's prediction `from` moved (translated) to be centred on the observation `to`.
  void move_prediction(Track& t, const BoxTlwh& from, const Obs& to) const {
    const geometry::BoxTlbr b = corners(to);
    t.kf.x()(kSortCx) += 0.5 * (b.x1 + b.x2) - from.center_x();
    t.kf.x()(kSortCy) += 0.5 * (b.y1 + b.y2) - from.center_y();
  }
  // Fusion: tracker k held on its prediction (taken as the observation: no information, it stays on output).
  void hold(int k, const Frame& f);
  // Fusion: tracker k coasts on its cluster (radar-placed box, radar velocity).
  void coast(int k, const Frame& f, const RadarCluster& cluster, int cluster_index);
  [[nodiscard]] bool range_forbidden(const Track& t, const Det& det) const {
    if (!fusion_.enabled || !fusion_.range_gate) return false;
    const RadarCluster* cl = radar_.cluster_of(evidence_of(det));
    return cl != nullptr &&
           !anchor_range_consistent(t.anchor, cl->range_m, frame_count_, params_.frame_rate_hz, fusion_);
  }
  Obs previous_observation(const Track& t) const;
  [[nodiscard]] double overlap(const geometry::BoxTlbr& a, const geometry::BoxTlbr& b) const {
    return kHybrid && hybrid_.height_modulated_iou ? geometry::iou_height_modulated(a, b)
                                                   : geometry::iou_plain(a, b);
  }
  // Pairs (det, trk) of linear_sum_assignment(cost) for a dense det x trk matrix; empty on a rejected matrix.
  std::vector<std::pair<int, int>> assign_dense(const std::vector<double>& cost, int rows, int cols);
  // Overlap scores of a rows x cols problem: every cell up to dense_assignment_max_cells (as the reference),
  // above it only the overlapping pairs (the other cells are 0 and never pass the IoU filter).
  struct ScoreTable {
    int rows = 0;
    int cols = 0;
    bool dense = true;
    std::vector<double> cells;       // dense: row-major
    std::vector<CostEntry> entries;  // sparse: sorted by (row, col), cost = score
    [[nodiscard]] double at(int r, int c) const {
      if (dense) return cells[static_cast<std::size_t>(r * cols + c)];
      const auto it = std::lower_bound(entries.begin(), entries.end(), std::make_pair(r, c),
                                       [](const CostEntry& e, const std::pair<int, int>& key) {
                                         return std::make_pair(e.row, e.col) < key;
                                       });
      return it != entries.end() && it->row == r && it->col == c ? it->cost : 0.0;
    }
    // fn(row, col, score&) on every cell (dense) or stored pair (sparse).
    template <typename Fn>
    void for_each(Fn&& fn) {
      if (dense) {
        for (int r = 0; r < rows; ++r)
          for (int c = 0; c < cols; ++c)
            fn(r, c, cells[static_cast<std::size_t>(r * cols + c)]);
      } else {
        for (CostEntry& e : entries)
          fn(e.row, e.col, e.cost);
      }
    }
    // numpy's max(score) > thresh: false when a score is NaN.
    [[nodiscard]] bool any_nan_or_max_above(double thresh) const;
  };
  [[nodiscard]] ScoreTable overlap_table(const std::vector<geometry::BoxTlbr>& a,
                                         const std::vector<geometry::BoxTlbr>& b) const {
    ScoreTable t;
    t.rows = static_cast<int>(a.size());
    t.cols = static_cast<int>(b.size());
    t.dense = static_cast<long long>(a.size()) * static_cast<long long>(b.size()) <=
              params_.dense_assignment_max_cells;
    if (t.dense) {
      t.cells.resize(a.size() * b.size());
      for (std::size_t i = 0; i < a.size(); ++i)
        for (std::size_t j = 0; j < b.size(); ++j)
          t.cells[i * b.size() + j] = overlap(a[i], b[j]);
    } else {
      for (const auto& [i, j] : overlapping_pairs(a, b, 0.0))
        t.entries.push_back({i, j, overlap(a[static_cast<std::size_t>(i)], b[static_cast<std::size_t>(j)])});
    }
    return t;
  }
  // linear_sum_assignment(-score): dense for a dense table, else the positive entries per connected component
  // (pairs with score <= 0 cannot pass the IoU filter).
  std::vector<std::pair<int, int>> assign_max(const ScoreTable& score);
  // BYTE stage with the RCM cost, or with IoU (and TCM for Hybrid-SORT).
  void byte_match_rcm(Frame& f, ScoreTable& iou_left);
  void byte_match_iou(Frame& f, ScoreTable& iou_left);
  // Large frames: the full assignment solved separately on each connected component of overlapping pairs
  // (an approximation of the dense solve: non-overlapping pairs never survive the IoU filter).
  // `pairs` are the overlapping (det, trk) pairs, sorted, with their costs; the other cells of a component
  // are costed with pair_cost.
  template <typename CostFn>
  std::vector<std::pair<int, int>> assign_by_components(int n_det, int n_trk,
                                                        const std::vector<std::pair<int, int>>& pairs,
                                                        const std::vector<double>& pair_costs,
                                                        CostFn& pair_cost);
  const RadarEvidence* evidence_of(const Det& d) const { return radar_.evidence_of(d.input_index); }

  TrackerKind kind_;
  OcSortConfig params_;
  HybridSortConfig hybrid_;
  RcmConfig rcm_;
  FusionConfig fusion_;
  double radar_yaw_in_body_deg_;  // for the world-frame state
  [[nodiscard]] FusionStep fusion_step() const {
    return {frame_count_, params_.frame_rate_hz, &radar_.geometry()};
  }
  std::shared_ptr<IdCounter> ids_;
  int class_filter_;
  std::uint32_t frame_count_ = 0;
  bool seconds_;
  FrameClock clock_;
  int max_age_ = 30;  // in clock steps
  std::size_t max_tracks_ = 10000;
  std::vector<std::unique_ptr<Track>> trackers_;  // behind pointers: compaction moves pointers, not tracks
  TrackerStats stats_;
  geometry::LinearSumAssignmentSolver solver_;
  geometry::Assignment assignment_;
  LimitedAssignment limited_;
  FrameRadar radar_;                    // this frame's radar evidence and clusters
  std::vector<char> coasted_clusters_;  // this frame's clusters a tracker coasted on
  std::vector<char> shared_clusters_;   // this frame's clusters explaining two detections (relaxed pairs)
};

template <int M>
Obs SortTracker<M>::previous_observation(const Track& t) const {
  for (int i = 0; i < params_.delta_t; ++i) {
    const int dt = params_.delta_t - i;
    auto it = t.observations.find(t.age - dt);
    if (it != t.observations.end()) return it->second;
  }
  return t.observations.empty() ? kNoObservation : t.observations.rbegin()->second;
}

template <int M>
void SortTracker<M>::observe(Track& t, const Det& det, bool camera) {
  const Obs& bbox = det.obs;
  if (kHybrid && observed(t.last_observation)) {
    // Directions of the four corners from each of the last delta_t observations, summed.
    std::array<Direction, 4> summed{};
    bool found = false;
    for (int i = 0; i < params_.delta_t; ++i) {
      auto it = t.observations.find(t.age - i - 1);
      if (it == t.observations.end()) continue;
      for (int k = 0; k < 4; ++k) {
        const auto p = corner(it->second, k);
        const auto q = corner(bbox, k);
        const Direction d = direction(p[0], p[1], q[0], q[1]);
        summed[static_cast<std::size_t>(k)][0] += d[0];
        summed[static_cast<std::size_t>(k)][1] += d[1];
      }
      found = true;
    }
    if (!found) {
      for (int k = 0; k < 4; ++k) {
        const auto p = corner(t.last_observation, k);
        const auto q = corner(bbox, k);
        summed[static_cast<std::size_t>(k)] = direction(p[0], p[1], q[0], q[1]);
      }
    }
    t.corner_velocity = summed;
    t.has_corner_velocity = true;
  } else if (observed(t.last_observation)) {
    Obs previous = kNoObservation;
    bool found = false;
    for (int i = 0; i < params_.delta_t && !found; ++i) {
      const int dt = params_.delta_t - i;
      auto it = t.observations.find(t.age - dt);
      if (it != t.observations.end()) {
        previous = it->second;
        found = true;
      }
    }
    if (!found) previous = t.last_observation;
    const double cx1 = obs_center_x(previous), cy1 = obs_center_y(previous);
    const double cx2 = obs_center_x(bbox), cy2 = obs_center_y(bbox);
    const double norm = std::sqrt((cy2 - cy1) * (cy2 - cy1) + (cx2 - cx1) * (cx2 - cx1)) + 1e-6;
    t.velocity_y = (cy2 - cy1) / norm;
    t.velocity_x = (cx2 - cx1) / norm;
    t.has_velocity = true;
  }
  t.last_observation = bbox;
  t.observations[t.age] = bbox;
  // Older ages are never looked up again (only the last delta_t ages and the newest one are).
  while (!t.observations.empty() && t.observations.begin()->first < t.age - params_.delta_t &&
         t.observations.size() > 1)
    t.observations.erase(t.observations.begin());
  t.time_since_update = 0;
  ++t.hits;
  ++t.hit_streak;
  t.kf.update(measurement(bbox));
  if (!camera) {
    t.radar_supported = true;
    return;
  }
  if constexpr (kHybrid) {
    t.confidence_pre = t.confidence;
    t.has_confidence_pre = true;
    t.confidence = obs_score(bbox);
  }
  t.score = obs_score(bbox);
  t.votes.add(det.class_id, obs_score(bbox));
  const RadarEvidence* ev = evidence_of(det);
  t.radar_supported = ev != nullptr;
  if (ev != nullptr) t.radar.update(*ev, frame_count_, rcm_);
  if (fusion_.enabled) {
    anchor_observe_camera(t.anchor, geometry::to_tlwh(corners(bbox)), radar_.cluster_of(ev), fusion_step(),
                          fusion_);
    if (ev != nullptr && shared_clusters_[static_cast<std::size_t>(ev->cluster_index)] != 0)
      t.anchor.shared_frame = frame_count_;
  }
}

template <int M>
void SortTracker<M>::hold(int k, const Frame& f) {
  Track& t = *trackers_[static_cast<std::size_t>(k)];
  observe(t, Det{make_obs(f.trks[static_cast<std::size_t>(k)], t.confidence), 0, -1}, false);
  ++stats_.fusion_coast_frames;
}

template <int M>
void SortTracker<M>::coast(int k, const Frame& f, const RadarCluster& cluster, int cluster_index) {
  Track& t = *trackers_[static_cast<std::size_t>(k)];
  const BoxTlwh predicted = geometry::to_tlwh(f.trks[static_cast<std::size_t>(k)]);
  const BoxTlwh coast_box = anchor_coast_box(t.anchor, cluster, predicted);
  const bool held =
      coast_holds(coast_box, predicted, fusion_) || coast_shared_held(t.anchor, fusion_step(), fusion_);
  if (held) ++stats_.fusion_coast_holds;
  const geometry::BoxTlbr box = held ? f.trks[static_cast<std::size_t>(k)] : geometry::to_tlbr(coast_box);
  observe(t, Det{make_obs(box, t.confidence), 0, -1}, false);
  anchor_observe_radar(t.anchor, cluster, fusion_step(), fusion_);
  const RadarEvidence ev = evidence_from_cluster(cluster, cluster_index, rcm_);
  if (ev.valid) t.radar.update(ev, frame_count_, rcm_);
  if (cluster_index >= 0 && static_cast<std::size_t>(cluster_index) < coasted_clusters_.size())
    coasted_clusters_[static_cast<std::size_t>(cluster_index)] = 1;
  ++stats_.fusion_coast_frames;
}

template <int M>
void SortTracker<M>::add_radar_backed(const FrameInput& input, Frame& f) {
  if (!radar_.active()) return;
  std::vector<char> free_det(input.detections.size(), 0);
  for (int d : f.unmatched_dets)
    free_det[static_cast<std::size_t>(f.high[static_cast<std::size_t>(d)].input_index)] = 1;
  for (std::size_t d = 0; d < f.low.size(); ++d)
    if (f.low_used[d] == 0) free_det[static_cast<std::size_t>(f.low[d].input_index)] = 1;
  std::vector<char> claimed = radar_.taken_clusters(input, free_det, params_.low_thresh);
  for (int d : f.unmatched_dets) {  // a high detection left over is born anyway: its cluster is its own
    const RadarEvidence* ev = evidence_of(f.high[static_cast<std::size_t>(d)]);
    if (ev != nullptr) claimed[static_cast<std::size_t>(ev->cluster_index)] = 1;
  }
  for (std::size_t d = 0; d < f.low.size(); ++d) {
    const Det& det = f.low[d];
    if (f.low_used[d] != 0 || obs_score(det.obs) < fusion_.radar_birth_min_score) continue;
    const RadarEvidence* ev = evidence_of(det);
    const RadarCluster* cl = radar_.cluster_of(ev);
    if (cl == nullptr || cl->point_count < fusion_.min_point_count) continue;
    const auto c = static_cast<std::size_t>(ev->cluster_index);
    if (claimed[c] != 0 || (c < coasted_clusters_.size() && coasted_clusters_[c] != 0)) continue;
    claimed[c] = 1;  // one birth per cluster
    f.low_used[d] = 1;
    f.unmatched_dets.push_back(static_cast<int>(f.high.size()));
    f.high.push_back(det);
  }
}

template <int M>
std::vector<int> SortTracker<M>::fuse_unmatched(const FrameInput& input, Frame& f) {
  const double rate = params_.frame_rate_hz;
  std::vector<int> rest;
  std::vector<int> asking;
  for (int k : f.unmatched_trks) {
    Track& t = *trackers_[static_cast<std::size_t>(k)];
    // Only trackers being output (an unbroken hit streak) coast; tentative ones never start on radar alone.
    const bool confirmed = t.hit_streak >= params_.min_hits;
    if (!confirmed || !anchor_may_coast(t.anchor, frame_count_, rate, fusion_) ||
        (!fusion_.coast_without_radar && !t.anchor.valid)) {
      rest.push_back(k);
    } else {
      asking.push_back(k);
    }
  }
  if (fusion_.coast_without_radar) {
    for (int k : asking)
      hold(k, f);
    return rest;
  }
  if (fusion_.refind_min_iou > 0.0 && !asking.empty()) {
    std::vector<char> scratch(input.detections.size(), 0);
    asking = refind_coasting(asking, f, young_matches(f, scratch));
  }
  if (asking.empty()) return rest;
  if (!input.radar_available) {
    for (int k : asking) {
      if (anchor_may_hold(trackers_[static_cast<std::size_t>(k)]->anchor, frame_count_, rate, fusion_)) {
        hold(k, f);
      } else {
        rest.push_back(k);
      }
    }
    return rest;
  }
  std::vector<char> free_det(input.detections.size(), 0);
  for (int d : f.unmatched_dets)
    free_det[static_cast<std::size_t>(f.high[static_cast<std::size_t>(d)].input_index)] = 1;
  const std::vector<std::pair<int, int>> young = young_matches(f, free_det);
  for (std::size_t d = 0; d < f.low.size(); ++d)
    if (f.low_used[d] == 0) free_det[static_cast<std::size_t>(f.low[d].input_index)] = 1;
  const std::vector<char> taken = radar_.taken_clusters(input, free_det, params_.low_thresh);
  std::vector<AnchorQuery> queries;
  for (int k : asking) {
    const Track& t = *trackers_[static_cast<std::size_t>(k)];
    queries.push_back({geometry::to_tlwh(f.trks[static_cast<std::size_t>(k)]), &t.anchor,
                       t.radar.valid ? &t.radar : nullptr});
  }
  const std::vector<int> found = match_anchor_clusters_detections_first(
      queries, input.clusters, taken, radar_.free_detection_clusters(input, free_det, params_.low_thresh),
      fusion_step(), fusion_, rcm_);
  for (std::size_t q = 0; q < asking.size(); ++q) {
    const int k = asking[q];
    Track& t = *trackers_[static_cast<std::size_t>(k)];
    if (found[q] < 0) {
      // A scan without the track's cluster: held while the last cluster is at most radar_gap_s old.
      if (fusion_.coast && anchor_may_hold(t.anchor, frame_count_, rate, fusion_)) {
        hold(k, f);
      } else {
        rest.push_back(k);
      }
      continue;
    }
    const BoxTlwh& p = queries[q].predicted;
    const Det* hit = fusion_.relaxed
                         ? take_relaxed_detection(input.clusters[static_cast<std::size_t>(found[q])],
                                                  found[q], t.anchor, p, f, young)
                         : nullptr;
    if (hit != nullptr) {
      // The prediction is moved to the box first (the displacement is the camera's), then updated.
      move_prediction(t, p, hit->obs);
      observe(t, *hit);
      ++stats_.fusion_relaxed_matches;
    } else if (fusion_.coast) {
      coast(k, f, input.clusters[static_cast<std::size_t>(found[q])], found[q]);
    } else {
      rest.push_back(k);
    }
  }
  std::sort(rest.begin(), rest.end());
  return rest;
}

template <int M>
std::vector<int> SortTracker<M>::refind_coasting(const std::vector<int>& asking, Frame& f,
                                                 const std::vector<std::pair<int, int>>& young) {
  std::vector<std::size_t> coasting;  // into `asking`: trackers whose box comes from the radar
  std::vector<BoxTlwh> boxes;
  for (std::size_t q = 0; q < asking.size(); ++q) {
    if (trackers_[static_cast<std::size_t>(asking[q])]->anchor.coast_steps == 0) continue;
    coasting.push_back(q);
    boxes.push_back(geometry::to_tlwh(f.trks[static_cast<std::size_t>(asking[q])]));
  }
  // Candidates: the unmatched high detections, then the young trackers' (index into `young` + offset).
  std::vector<BoxTlwh> detections;
  for (int d : f.unmatched_dets)
    detections.push_back(geometry::to_tlwh(corners(f.high[static_cast<std::size_t>(d)].obs)));
  const std::size_t young_from = detections.size();
  for (const auto& [d, k] : young) {
    (void)k;
    detections.push_back(geometry::to_tlwh(corners(f.high[static_cast<std::size_t>(d)].obs)));
  }
  if (coasting.empty() || detections.empty()) return asking;
  const std::vector<int> pairs = refind_coasting_pairs(boxes, detections, fusion_);
  std::vector<char> refound(asking.size(), 0);
  std::vector<char> used(young_from, 0);
  for (std::size_t i = 0; i < coasting.size(); ++i) {
    if (pairs[i] < 0) continue;
    const auto c = static_cast<std::size_t>(pairs[i]);
    int det = 0;
    if (c < young_from) {
      det = f.unmatched_dets[c];
      used[c] = 1;
    } else {
      const auto& [d, k] = young[c - young_from];
      Track& other = *trackers_[static_cast<std::size_t>(k)];
      if (other.merged) continue;              // already merged into another tracker
      other.merged = true;                     // removed at the end of this update
      other.time_since_update = max_age_ + 1;  // never output
      other.hit_streak = 0;
      det = d;
    }
    observe(*trackers_[static_cast<std::size_t>(asking[coasting[i]])], f.high[static_cast<std::size_t>(det)]);
    ++stats_.fusion_relaxed_matches;
    refound[coasting[i]] = 1;
  }
  std::vector<int> left;
  for (std::size_t d = 0; d < f.unmatched_dets.size(); ++d)
    if (used[d] == 0) left.push_back(f.unmatched_dets[d]);
  f.unmatched_dets = std::move(left);
  std::vector<int> rest;
  for (std::size_t q = 0; q < asking.size(); ++q)
    if (refound[q] == 0) rest.push_back(asking[q]);
  return rest;
}

template <int M>
void SortTracker<M>::revive_lost(Frame& f) {
  if (f.unmatched_trks.empty() || f.unmatched_dets.empty()) return;
  std::vector<ReviveQuery> queries;
  for (int k : f.unmatched_trks)
    queries.push_back({&trackers_[static_cast<std::size_t>(k)]->anchor});
  std::vector<ReviveCandidate> candidates;
  for (int d : f.unmatched_dets) {
    const Det& det = f.high[static_cast<std::size_t>(d)];
    candidates.push_back({geometry::to_tlwh(corners(det.obs)), radar_.cluster_of(evidence_of(det))});
  }
  const std::vector<int> pairs = revive_lost_pairs(queries, candidates, fusion_step(), fusion_);
  std::vector<char> taken(f.unmatched_dets.size(), 0);
  std::vector<int> rest;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const int k = f.unmatched_trks[q];
    if (pairs[q] < 0) {
      rest.push_back(k);
      continue;
    }
    const auto c = static_cast<std::size_t>(pairs[q]);
    const Det& det = f.high[static_cast<std::size_t>(f.unmatched_dets[c])];
    Track& t = *trackers_[static_cast<std::size_t>(k)];
    // As a relaxed pair: the prediction is moved to the detection (it drifted while lost), then updated.
    move_prediction(t, geometry::to_tlwh(f.trks[static_cast<std::size_t>(k)]), det.obs);
    observe(t, det);
    taken[c] = 1;
    ++stats_.fusion_revivals;
  }
  std::vector<int> left;
  for (std::size_t c = 0; c < f.unmatched_dets.size(); ++c)
    if (taken[c] == 0) left.push_back(f.unmatched_dets[c]);
  f.unmatched_dets = std::move(left);
  f.unmatched_trks = std::move(rest);
}

template <int M>
std::vector<std::pair<int, int>> SortTracker<M>::young_matches(const Frame& f,
                                                               std::vector<char>& free_det) const {
  // A tracker started a moment ago (between two scans, when the confirmed one could not re-find its box)
  // gives its detection up to the confirmed tracker whose cluster explains it.
  const int young_steps = fusion_steps(fusion_.radar_gap_s, params_.frame_rate_hz) + 1;
  std::vector<std::pair<int, int>> young;  // (det, tracker)
  for (const auto& [d, k] : f.matches) {
    const Track& t = *trackers_[static_cast<std::size_t>(k)];
    if (t.hit_streak < params_.min_hits && t.age <= young_steps && t.time_since_update <= max_age_) {
      young.emplace_back(d, k);
      free_det[static_cast<std::size_t>(f.high[static_cast<std::size_t>(d)].input_index)] = 1;
    }
  }
  return young;
}

template <int M>
const typename SortTracker<M>::Det* SortTracker<M>::take_relaxed_detection(
    const RadarCluster& cl, int cluster, const RadarAnchor& anchor, const BoxTlwh& predicted, Frame& f,
    const std::vector<std::pair<int, int>>& young) {
  if (!relaxed_unshared(anchor, fusion_step(), fusion_)) return nullptr;
  auto explains = [&](const Det& d) {
    const RadarEvidence* ev = evidence_of(d);
    const BoxTlwh box = geometry::to_tlwh(corners(d.obs));
    return ev != nullptr && ev->cluster_index == cluster &&
           relaxed_size_compatible(box, predicted, fusion_) &&
           relaxed_offset_consistent(box, predicted, anchor, cl, fusion_);
  };
  for (auto it = f.unmatched_dets.begin(); it != f.unmatched_dets.end(); ++it) {
    const Det& d = f.high[static_cast<std::size_t>(*it)];
    if (!explains(d)) continue;
    f.unmatched_dets.erase(it);
    return &d;
  }
  for (std::size_t d = 0; d < f.low.size(); ++d) {
    if (f.low_used[d] != 0 || !explains(f.low[d])) continue;
    f.low_used[d] = 1;
    return &f.low[d];
  }
  for (const auto& [d, k] : young) {
    Track& other = *trackers_[static_cast<std::size_t>(k)];
    if (other.merged || !explains(f.high[static_cast<std::size_t>(d)])) continue;
    other.merged = true;                     // removed at the end of this update
    other.time_since_update = max_age_ + 1;  // never output
    other.hit_streak = 0;
    return &f.high[static_cast<std::size_t>(d)];
  }
  return nullptr;
}

template <int M>
std::vector<std::pair<int, int>> SortTracker<M>::assign_dense(const std::vector<double>& cost, int rows,
                                                              int cols) {
  std::vector<std::pair<int, int>> pairs;
  if (!solver_.solve(cost.data(), rows, cols, false, assignment_).is_ok()) return pairs;
  for (std::size_t k = 0; k < assignment_.row_indices.size(); ++k)
    pairs.emplace_back(assignment_.row_indices[k], assignment_.col_indices[k]);
  return pairs;
}

template <int M>
template <typename CostFn>
std::vector<std::pair<int, int>> SortTracker<M>::assign_by_components(
    int n_det, int n_trk, const std::vector<std::pair<int, int>>& pairs,
    const std::vector<double>& pair_costs, CostFn& pair_cost) {
  std::vector<int> parent(static_cast<std::size_t>(n_det + n_trk));
  for (std::size_t k = 0; k < parent.size(); ++k)
    parent[k] = static_cast<int>(k);
  auto root = [&parent](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (const auto& [d, t] : pairs) {
    const int a = root(d), b = root(n_det + t);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  // Components in ascending order of their root (the smallest det index in them).
  std::vector<char> has_pairs(static_cast<std::size_t>(n_det + n_trk), 0);
  for (const auto& [d, t] : pairs) {
    (void)t;
    has_pairs[static_cast<std::size_t>(root(d))] = 1;
  }
  std::vector<int> group_of(static_cast<std::size_t>(n_det + n_trk), -1);  // by root
  int groups = 0;
  for (int n = 0; n < n_det + n_trk; ++n)
    if (has_pairs[static_cast<std::size_t>(n)]) group_of[static_cast<std::size_t>(n)] = groups++;
  std::vector<std::vector<int>> ds(static_cast<std::size_t>(groups)), ts(static_cast<std::size_t>(groups));
  std::vector<int> local(static_cast<std::size_t>(n_det + n_trk), -1);
  for (int d = 0; d < n_det; ++d) {
    const int g = group_of[static_cast<std::size_t>(root(d))];
    if (g < 0) continue;
    local[static_cast<std::size_t>(d)] = static_cast<int>(ds[static_cast<std::size_t>(g)].size());
    ds[static_cast<std::size_t>(g)].push_back(d);
  }
  for (int t = 0; t < n_trk; ++t) {
    const int g = group_of[static_cast<std::size_t>(root(n_det + t))];
    if (g < 0) continue;
    local[static_cast<std::size_t>(n_det + t)] = static_cast<int>(ts[static_cast<std::size_t>(g)].size());
    ts[static_cast<std::size_t>(g)].push_back(t);
  }
  std::vector<std::vector<std::size_t>> pairs_of(static_cast<std::size_t>(groups));
  for (std::size_t k = 0; k < pairs.size(); ++k)
    pairs_of[static_cast<std::size_t>(group_of[static_cast<std::size_t>(root(pairs[k].first))])].push_back(k);
  std::vector<std::pair<int, int>> matched;
  std::vector<double> cost;
  std::vector<char> known;
  for (std::size_t g = 0; g < static_cast<std::size_t>(groups); ++g) {
    const int nr = static_cast<int>(ds[g].size()), nc = static_cast<int>(ts[g].size());
    const std::size_t cells = static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc);
    cost.resize(cells);
    known.assign(cells, 0);
    for (std::size_t k : pairs_of[g]) {
      const auto [d, t] = pairs[k];
      const std::size_t cell = static_cast<std::size_t>(local[static_cast<std::size_t>(d)] * nc +
                                                        local[static_cast<std::size_t>(n_det + t)]);
      cost[cell] = pair_costs[k];
      known[cell] = 1;
    }
    for (int a = 0; a < nr; ++a)
      for (int b = 0; b < nc; ++b) {
        const std::size_t cell = static_cast<std::size_t>(a * nc + b);
        if (known[cell]) continue;
        double iou_v = 0.0;
        cost[cell] = pair_cost(ds[g][static_cast<std::size_t>(a)], ts[g][static_cast<std::size_t>(b)], iou_v);
      }
    for (const auto& [a, b] : assign_dense(cost, nr, nc))
      matched.emplace_back(ds[g][static_cast<std::size_t>(a)], ts[g][static_cast<std::size_t>(b)]);
  }
  std::sort(matched.begin(), matched.end());
  return matched;
}

template <int M>
std::vector<std::pair<int, int>> SortTracker<M>::assign_max(const ScoreTable& score) {
  if (score.dense) {
    std::vector<double> neg(score.cells.size());
    for (std::size_t k = 0; k < score.cells.size(); ++k)
      neg[k] = -score.cells[k];
    return assign_dense(neg, score.rows, score.cols);
  }
  std::vector<CostEntry> entries;
  for (const CostEntry& e : score.entries)
    if (e.cost > 0.0) entries.push_back({e.row, e.col, -e.cost});
  return limited_.solve(score.rows, score.cols, entries, 0.0).matches;
}

// np.setdiff1d(a, b): sorted unique values of a not in b.
std::vector<int> setdiff(std::vector<int> a, std::vector<int> b) {
  std::sort(a.begin(), a.end());
  a.erase(std::unique(a.begin(), a.end()), a.end());
  std::sort(b.begin(), b.end());
  std::vector<int> out;
  for (int v : a)
    if (!std::binary_search(b.begin(), b.end(), v)) out.push_back(v);
  return out;
}

bool any_nan_or_max_above(const std::vector<double>& m, double thresh) {
  double best = -std::numeric_limits<double>::infinity();
  for (double v : m) {
    if (std::isnan(v)) return false;  // numpy's max is NaN, and NaN > thresh is false
    best = std::max(best, v);
  }
  return best > thresh;
}

template <int M>
bool SortTracker<M>::ScoreTable::any_nan_or_max_above(double thresh) const {
  if (dense) return usvt::track::detail::any_nan_or_max_above(cells, thresh);
  // The cells not stored are 0.
  double best = static_cast<long long>(entries.size()) < static_cast<long long>(rows) * cols
                    ? 0.0
                    : -std::numeric_limits<double>::infinity();
  for (const CostEntry& e : entries) {
    if (std::isnan(e.cost)) return false;
    best = std::max(best, e.cost);
  }
  return best > thresh;
}

template <int M>
std::vector<TrackOutput> SortTracker<M>::update(const FrameInput& input) {
  const std::uint32_t previous_frame = begin_frame(clock_, frame_count_, input, stats_);
  // Time base seconds: steps of dropped frames are predicted as frames without observation (the re-update
  // replays the gap), without breaking the hit streak; at most past the maximum age.
  const int skipped_steps =
      !seconds_ || previous_frame == 0
          ? 0
          : static_cast<int>(std::min<std::uint32_t>(frame_count_ - previous_frame - 1,
                                                     static_cast<std::uint32_t>(std::max(0, max_age_)) + 1U));
  Frame f;
  take_detections(input, f);
  predict_all(skipped_steps, f);
  associate_first(f);
  byte_stage(f);
  recover_by_observation(f);
  if (fusion_.enabled) {
    coasted_clusters_.assign(input.clusters.size(), 0);
    f.unmatched_trks = fuse_unmatched(input, f);
    if (fusion_.radar_births) add_radar_backed(input, f);
    if (fusion_.revive_max_s > 0.0) revive_lost(f);
  }
  mark_unmatched(f);
  cap_tracks(f.unmatched_dets.size());
  start_tracks(f);
  radar_.end();
  std::vector<TrackOutput> out = emit_outputs();
  remove_expired();
  return out;
}

template <int M>
void SortTracker<M>::take_detections(const FrameInput& input, Frame& f) {
  radar_.begin(input, rcm_.enabled || fusion_.enabled, rcm_,
               fusion_.enabled ? std::optional<double>(radar_yaw_in_body_deg_) : std::nullopt);
  if (fusion_.enabled) shared_clusters_ = radar_.shared_clusters(input, params_.low_thresh);
  const ScoreSplit split = split_by_score(input.detections, class_filter_, params_.det_thresh,
                                          params_.low_thresh, stats_.invalid_detections);
  auto make = [&input](int k) {
    const Detection& in = input.detections[static_cast<std::size_t>(k)];
    return Det{make_obs(geometry::to_tlbr(in.box), in.score), in.class_id, k};
  };
  for (int k : split.high)
    f.high.push_back(make(k));
  for (int k : split.low)
    f.low.push_back(make(k));
}

template <int M>
void SortTracker<M>::predict(Track& t, int skipped_steps) const {
  for (int k = 0; k < skipped_steps; ++k) {
    if (t.kf.x()(kAreaVelocity) + t.kf.x()(kSortArea) <= 0.0) t.kf.x()(kAreaVelocity) *= 0.0;
    t.kf.predict();
    t.kf.update_missing();
    ++t.age;
    ++t.time_since_update;
  }
  if (t.kf.x()(kAreaVelocity) + t.kf.x()(kSortArea) <= 0.0) t.kf.x()(kAreaVelocity) *= 0.0;
  t.kf.predict();
  ++t.age;
  if (t.time_since_update > skipped_steps) t.hit_streak = 0;
  ++t.time_since_update;
}

template <int M>
void SortTracker<M>::predict_all(int skipped_steps, Frame& f) {
  // Trackers whose prediction is not finite are dropped, as the reference drops NaN rows.
  std::vector<char> drop(trackers_.size(), 0);
  for (std::size_t i = 0; i < trackers_.size(); ++i) {
    Track& t = *trackers_[i];
    predict(t, skipped_steps);
    // Past the maximum age during the dropped frames: the reference would have removed it there.
    if (skipped_steps > 0 && t.time_since_update - 1 > max_age_) {
      drop[i] = 1;
      continue;
    }
    geometry::BoxTlbr b;
    sort_state_to_corners(t.kf.x(), SortKalman<M>::kRatio, b.x1, b.y1, b.x2, b.y2);
    if (!(std::isfinite(b.x1) && std::isfinite(b.y1) && std::isfinite(b.x2) && std::isfinite(b.y2))) {
      drop[i] = 1;
      continue;
    }
    if constexpr (kHybrid) {
      f.kalman_score.push_back(std::clamp(t.kf.x()(kSortConfidence), params_.det_thresh, 1.0));
      const double extrapolated = t.has_confidence_pre && t.confidence_pre != 0.0
                                      ? t.confidence - (t.confidence_pre - t.confidence)
                                      : t.confidence;
      f.simple_score.push_back(std::clamp(extrapolated, params_.low_thresh, params_.det_thresh));
    }
    f.trks.push_back(b);
  }
  erase_flagged(trackers_, drop);
}

template <int M>
void SortTracker<M>::associate_first(Frame& f) {
  // IoU + velocity direction consistency (+ TCM for Hybrid-SORT).
  if (trackers_.empty()) {
    for (int d = 0; d < static_cast<int>(f.high.size()); ++d)
      f.unmatched_dets.push_back(d);
    return;
  }
  const std::vector<TrackCue> cues = track_cues();
  split_first_matches(f.high.empty() ? std::vector<std::pair<int, int>>{} : solve_first(f, cues), f);
  for (const auto& [d, t] : f.matches)
    observe(*trackers_[static_cast<std::size_t>(t)], f.high[static_cast<std::size_t>(d)]);
}

template <int M>
std::vector<typename SortTracker<M>::TrackCue> SortTracker<M>::track_cues() const {
  std::vector<TrackCue> cues(trackers_.size());
  for (std::size_t t = 0; t < trackers_.size(); ++t) {
    const Track& trk = *trackers_[t];
    TrackCue& c = cues[t];
    c.prev = previous_observation(trk);
    c.valid = obs_score(c.prev) < 0.0 ? 0.0 : 1.0;
    c.pcx = obs_center_x(c.prev);
    c.pcy = obs_center_y(c.prev);
    if (trk.has_velocity) c.velocity = {trk.velocity_y, trk.velocity_x};
  }
  return cues;
}

template <int M>
double SortTracker<M>::first_cost(const Frame& f, const std::vector<TrackCue>& cues, int d, int t,
                                  double& iou_out) const {
  // -(IoU + direction term) of a pair, in the reference's operation order.
  const Track& trk = *trackers_[static_cast<std::size_t>(t)];
  if (range_forbidden(trk, f.high[static_cast<std::size_t>(d)])) {
    iou_out = 0.0;
    return 0.0;
  }
  const TrackCue& c = cues[static_cast<std::size_t>(t)];
  const Obs& o = f.high[static_cast<std::size_t>(d)].obs;
  const double score = obs_score(o);
  double angle_cost = 0.0;
  if constexpr (kHybrid) {
    for (int k = 0; k < 4; ++k) {
      const auto p = corner(c.prev, k);
      const auto q = corner(o, k);
      const Direction v =
          trk.has_corner_velocity ? trk.corner_velocity[static_cast<std::size_t>(k)] : Direction{0.0, 0.0};
      angle_cost +=
          ((c.valid * direction_consistency(v, direction(p[0], p[1], q[0], q[1]))) * params_.inertia) * score;
    }
    angle_cost -= std::abs(f.kalman_score[static_cast<std::size_t>(t)] - score) * hybrid_.tcm_first_weight;
  } else {
    const Direction to_det = direction(c.pcx, c.pcy, obs_center_x(o), obs_center_y(o));
    angle_cost = ((c.valid * direction_consistency(c.velocity, to_det)) * params_.inertia) * score;
  }
  iou_out = overlap(corners(o), f.trks[static_cast<std::size_t>(t)]);
  return -(iou_out + angle_cost);
}

template <int M>
std::vector<std::pair<int, int>> SortTracker<M>::solve_first(const Frame& f,
                                                             const std::vector<TrackCue>& cues) {
  const int n_det = static_cast<int>(f.high.size());
  const int n_trk = static_cast<int>(trackers_.size());
  auto pair_cost = [&](int d, int t, double& iou_out) { return first_cost(f, cues, d, t, iou_out); };
  // Pairs above the IoU threshold, for the one-to-one shortcut of the reference.
  std::vector<std::pair<int, int>> above;
  const bool dense = static_cast<long long>(n_det) * n_trk <= params_.dense_assignment_max_cells;
  std::vector<double> cost;
  std::vector<std::pair<int, int>> candidate_pairs;  // sparse: overlapping pairs and their costs
  std::vector<double> candidate_costs;
  if (dense) {
    cost.resize(static_cast<std::size_t>(n_det) * static_cast<std::size_t>(n_trk));
    for (int d = 0; d < n_det; ++d)
      for (int t = 0; t < n_trk; ++t) {
        double iou_v = 0.0;
        cost[static_cast<std::size_t>(d * n_trk + t)] = pair_cost(d, t, iou_v);
        if (iou_v > params_.iou_thresh) above.emplace_back(d, t);
      }
  } else {
    std::vector<geometry::BoxTlbr> det_boxes(static_cast<std::size_t>(n_det));
    for (int d = 0; d < n_det; ++d)
      det_boxes[static_cast<std::size_t>(d)] = corners(f.high[static_cast<std::size_t>(d)].obs);
    candidate_pairs = overlapping_pairs(det_boxes, f.trks, 0.0);
    candidate_costs.resize(candidate_pairs.size());
    for (std::size_t k = 0; k < candidate_pairs.size(); ++k) {
      const auto [d, t] = candidate_pairs[k];
      double iou_v = 0.0;
      candidate_costs[k] = pair_cost(d, t, iou_v);
      if (iou_v > params_.iou_thresh) above.emplace_back(d, t);
    }
  }
  std::vector<int> row_sum(static_cast<std::size_t>(n_det), 0);
  std::vector<int> col_sum(static_cast<std::size_t>(n_trk), 0);
  for (const auto& [d, t] : above) {
    ++row_sum[static_cast<std::size_t>(d)];
    ++col_sum[static_cast<std::size_t>(t)];
  }
  const bool one_to_one = *std::max_element(row_sum.begin(), row_sum.end()) == 1 &&
                          *std::max_element(col_sum.begin(), col_sum.end()) == 1;
  if (one_to_one) return above;
  if (dense) return assign_dense(cost, n_det, n_trk);
  return assign_by_components(n_det, n_trk, candidate_pairs, candidate_costs, pair_cost);
}

template <int M>
void SortTracker<M>::split_first_matches(const std::vector<std::pair<int, int>>& matched, Frame& f) const {
  const int n_det = static_cast<int>(f.high.size());
  const int n_trk = static_cast<int>(trackers_.size());
  if (matched.empty()) {
    for (int d = 0; d < n_det; ++d)
      f.unmatched_dets.push_back(d);
    for (int t = 0; t < n_trk; ++t)
      f.unmatched_trks.push_back(t);
    return;
  }
  std::vector<int> md, mt;
  for (const auto& [d, t] : matched) {
    md.push_back(d);
    mt.push_back(t);
  }
  std::vector<int> all_d(static_cast<std::size_t>(n_det)), all_t(static_cast<std::size_t>(n_trk));
  std::iota(all_d.begin(), all_d.end(), 0);
  std::iota(all_t.begin(), all_t.end(), 0);
  // The order of the reference: the sorted set differences, then the low-IoU matches in match order.
  f.unmatched_dets = setdiff(all_d, md);
  f.unmatched_trks = setdiff(all_t, mt);
  for (const auto& [d, t] : matched) {
    const Det& det = f.high[static_cast<std::size_t>(d)];
    if (overlap(corners(det.obs), f.trks[static_cast<std::size_t>(t)]) < params_.iou_thresh ||
        range_forbidden(*trackers_[static_cast<std::size_t>(t)], det)) {
      f.unmatched_dets.push_back(d);
      f.unmatched_trks.push_back(t);
    } else {
      f.matches.emplace_back(d, t);
    }
  }
}

template <int M>
void SortTracker<M>::byte_stage(Frame& f) {
  // Unmatched trackers (predicted boxes) vs low detections; RCM replaces its cost when enabled.
  f.low_used.assign(f.low.size(), 0);
  if (!params_.use_byte || f.low.empty() || f.unmatched_trks.empty()) return;
  std::vector<geometry::BoxTlbr> rows_box(f.low.size()), cols_box(f.unmatched_trks.size());
  for (std::size_t d = 0; d < f.low.size(); ++d)
    rows_box[d] = corners(f.low[d].obs);
  for (std::size_t k = 0; k < f.unmatched_trks.size(); ++k)
    cols_box[k] = f.trks[static_cast<std::size_t>(f.unmatched_trks[k])];
  ScoreTable iou_left = overlap_table(rows_box, cols_box);
  if (fusion_.enabled && fusion_.range_gate) {
    iou_left.for_each([&](int d, int k, double& v) {
      if (range_forbidden(*trackers_[static_cast<std::size_t>(f.unmatched_trks[static_cast<std::size_t>(k)])],
                          f.low[static_cast<std::size_t>(d)]))
        v = 0.0;
    });
  }
  if (rcm_.enabled) {
    byte_match_rcm(f, iou_left);
  } else if (iou_left.any_nan_or_max_above(params_.iou_thresh)) {
    byte_match_iou(f, iou_left);
  }
}

template <int M>
void SortTracker<M>::byte_match_rcm(Frame& f, ScoreTable& iou_left) {
  std::vector<CostEntry> entries;
  iou_left.for_each([&](int d, int k, double& iou_v) {
    if (!(iou_v > 0.0)) return;
    const RadarEvidence* ev = evidence_of(f.low[static_cast<std::size_t>(d)]);
    const Track& trk = *trackers_[static_cast<std::size_t>(f.unmatched_trks[static_cast<std::size_t>(k)])];
    const double radar = ev != nullptr ? normalized_radar_distance(trk.radar, *ev, frame_count_, rcm_)
                                       : rcm_.missing_radar_distance;
    entries.push_back({d, k, rcm_cost(radar, 1.0 - iou_v, rcm_)});
  });
  const MatchResult r = limited_.solve(iou_left.rows, iou_left.cols, entries, rcm_.assignment_thresh);
  std::vector<int> removed;
  for (const auto& [d, k] : r.matches) {
    const int t = f.unmatched_trks[static_cast<std::size_t>(k)];
    observe(*trackers_[static_cast<std::size_t>(t)], f.low[static_cast<std::size_t>(d)]);
    f.low_used[static_cast<std::size_t>(d)] = 1;
    removed.push_back(t);
    ++stats_.rcm_matches;
  }
  f.unmatched_trks = setdiff(f.unmatched_trks, removed);
}

template <int M>
void SortTracker<M>::byte_match_iou(Frame& f, ScoreTable& iou_left) {
  if constexpr (kHybrid) {
    // TCM: minus the difference between the extrapolated track confidence and the detection score.
    iou_left.for_each([&](int d, int k, double& v) {
      v -= std::abs(f.simple_score[static_cast<std::size_t>(f.unmatched_trks[static_cast<std::size_t>(k)])] -
                    obs_score(f.low[static_cast<std::size_t>(d)].obs)) *
           hybrid_.tcm_byte_weight;
    });
  }
  std::vector<int> removed;
  for (const auto& [d, k] : assign_max(iou_left)) {
    const int t = f.unmatched_trks[static_cast<std::size_t>(k)];
    if (iou_left.at(d, k) < params_.iou_thresh) continue;
    observe(*trackers_[static_cast<std::size_t>(t)], f.low[static_cast<std::size_t>(d)]);
    f.low_used[static_cast<std::size_t>(d)] = 1;
    removed.push_back(t);
  }
  f.unmatched_trks = setdiff(f.unmatched_trks, removed);
}

template <int M>
void SortTracker<M>::recover_by_observation(Frame& f) {
  // Observation-centric recovery: remaining high detections vs the trackers' last observations.
  if (f.unmatched_dets.empty() || f.unmatched_trks.empty()) return;
  std::vector<geometry::BoxTlbr> rows_box(f.unmatched_dets.size()), cols_box(f.unmatched_trks.size());
  for (std::size_t a = 0; a < f.unmatched_dets.size(); ++a)
    rows_box[a] = corners(f.high[static_cast<std::size_t>(f.unmatched_dets[a])].obs);
  for (std::size_t b = 0; b < f.unmatched_trks.size(); ++b)
    cols_box[b] = corners(trackers_[static_cast<std::size_t>(f.unmatched_trks[b])]->last_observation);
  ScoreTable iou_left = overlap_table(rows_box, cols_box);
  if (fusion_.enabled && fusion_.range_gate) {
    iou_left.for_each([&](int a, int b, double& v) {
      if (range_forbidden(*trackers_[static_cast<std::size_t>(f.unmatched_trks[static_cast<std::size_t>(b)])],
                          f.high[static_cast<std::size_t>(f.unmatched_dets[static_cast<std::size_t>(a)])]))
        v = 0.0;
    });
  }
  if (!iou_left.any_nan_or_max_above(params_.iou_thresh)) return;
  std::vector<int> removed_d, removed_t;
  for (const auto& [a, b] : assign_max(iou_left)) {
    if (iou_left.at(a, b) < params_.iou_thresh) continue;
    const int d = f.unmatched_dets[static_cast<std::size_t>(a)];
    const int t = f.unmatched_trks[static_cast<std::size_t>(b)];
    observe(*trackers_[static_cast<std::size_t>(t)], f.high[static_cast<std::size_t>(d)]);
    removed_d.push_back(d);
    removed_t.push_back(t);
  }
  // Re-sorted only when this stage runs (the order of new tracks, and so their ids, depends on it).
  f.unmatched_dets = setdiff(f.unmatched_dets, removed_d);
  f.unmatched_trks = setdiff(f.unmatched_trks, removed_t);
}

template <int M>
void SortTracker<M>::mark_unmatched(const Frame& f) {
  for (int t : f.unmatched_trks) {
    Track& trk = *trackers_[static_cast<std::size_t>(t)];
    trk.kf.update_missing();
    trk.has_confidence_pre = false;
    trk.radar_supported = false;
  }
}

template <int M>
void SortTracker<M>::cap_tracks(std::size_t births) {
  // Bounded: the longest-unmatched tracks go first (stable, so equal ages keep the reference order).
  if (trackers_.size() + births <= max_tracks_) return;
  const std::size_t keep = max_tracks_ > births ? max_tracks_ - births : 0;
  if (trackers_.size() <= keep) return;
  std::vector<std::size_t> order(trackers_.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return trackers_[x]->time_since_update < trackers_[y]->time_since_update;
  });
  std::vector<char> drop(trackers_.size(), 1);
  for (std::size_t k = 0; k < keep; ++k)
    drop[order[k]] = 0;
  erase_flagged(trackers_, drop);
  ++stats_.capped_frames;
}

template <int M>
void SortTracker<M>::start_tracks(const Frame& f) {
  for (int d : f.unmatched_dets) {
    const Det& det = f.high[static_cast<std::size_t>(d)];
    Track t;
    t.kf.initiate(measurement(det.obs));
    t.confidence = obs_score(det.obs);
    t.id = ids_->next();
    t.start_frame = frame_count_;
    t.score = obs_score(det.obs);
    t.votes.add(det.class_id, obs_score(det.obs));
    const RadarEvidence* ev = evidence_of(det);
    t.radar_supported = ev != nullptr;
    if (ev != nullptr) t.radar.update(*ev, frame_count_, rcm_);
    if (fusion_.enabled)
      anchor_observe_camera(t.anchor, geometry::to_tlwh(corners(det.obs)), radar_.cluster_of(ev),
                            fusion_step(), fusion_);
    ++stats_.tracks_created;
    trackers_.push_back(std::make_unique<Track>(std::move(t)));
  }
}

template <int M>
std::vector<TrackOutput> SortTracker<M>::emit_outputs() const {
  // In reverse tracker order, as the reference; the last observation as the box when there is one.
  std::vector<TrackOutput> out;
  for (std::size_t i = trackers_.size(); i-- > 0;) {
    const Track& trk = *trackers_[i];
    const bool shown = trk.time_since_update < 1 &&
                       (trk.hit_streak >= params_.min_hits ||
                        frame_count_ <= static_cast<std::uint32_t>(std::max(0, params_.min_hits)));
    if (!shown) continue;
    if (fusion_.enabled && anchor_hidden(trk.anchor, frame_count_, params_.frame_rate_hz, fusion_)) continue;
    geometry::BoxTlbr b;
    if (sum(trk.last_observation) < 0.0) {
      sort_state_to_corners(trk.kf.x(), SortKalman<M>::kRatio, b.x1, b.y1, b.x2, b.y2);
    } else {
      b = corners(trk.last_observation);
    }
    TrackOutput o;
    o.id = trk.id;
    o.class_id = class_filter_ != kAllClasses ? class_filter_ : trk.votes.best();
    o.box = geometry::to_tlwh(b);
    o.score = trk.score;
    o.velocity_u_pxps = trk.kf.x()(M + kSortCx) * params_.frame_rate_hz;
    o.velocity_v_pxps = trk.kf.x()(M + kSortCy) * params_.frame_rate_hz;
    if (trk.radar.valid) {
      o.radar_velocity_x_mps = trk.radar.velocity_mps.x();
      o.radar_velocity_y_mps = trk.radar.velocity_mps.y();
    }
    o.state = TrackState::kTracked;
    o.radar_supported = trk.radar_supported;
    o.age_frames = static_cast<std::uint32_t>(trk.age);
    o.hits = static_cast<std::uint32_t>(trk.hits);
    if (fusion_.enabled) anchor_fill_output(trk.anchor, fusion_step(), fusion_, o);
    out.push_back(o);
  }
  return out;
}

template <int M>
void SortTracker<M>::remove_expired() {
  // Trackers past max_age go (unless kept for a radar revival), in one stable pass.
  const FusionStep step = fusion_step();
  trackers_.erase(std::remove_if(trackers_.begin(), trackers_.end(),
                                 [this, &step](const std::unique_ptr<Track>& t) {
                                   if (t->merged) return true;
                                   return t->time_since_update > max_age_ &&
                                          !(fusion_.enabled && anchor_revivable(t->anchor, step, fusion_));
                                 }),
                  trackers_.end());
}

void write_obs(ByteWriter& w, const Obs& o) {
  for (double v : o)
    w.put(v);
}
bool read_obs(ByteReader& r, Obs& o) {
  for (double& v : o)
    if (!r.get(v)) return false;
  return true;
}

template <int M>
std::vector<std::uint8_t> SortTracker<M>::snapshot() const {
  ByteWriter w;
  w.put(kSnapshotMagic);
  w.put(kSnapshotVersion);
  w.put(static_cast<std::uint32_t>(kind_));
  w.put(static_cast<std::int32_t>(class_filter_));
  w.put(frame_count_);
  w.put(ids_->last);
  w.put(stats_);
  w.put(static_cast<std::uint32_t>(trackers_.size()));
  for (const auto& track : trackers_) {
    const Track& t = *track;
    w.put(t.id);
    const typename SortKalman<M>::Raw raw = t.kf.raw();
    w.put_matrix(raw.x);
    w.put_matrix(raw.P);
    w.put(static_cast<std::uint8_t>(raw.observed));
    w.put(static_cast<std::uint8_t>(raw.has_saved));
    w.put_matrix(raw.saved_x);
    w.put_matrix(raw.saved_P);
    w.put_matrix(raw.last_z);
    w.put(static_cast<std::int32_t>(raw.missing_since_obs));
    w.put(static_cast<std::uint8_t>(raw.has_last_z));
    w.put(static_cast<std::int32_t>(t.time_since_update));
    w.put(static_cast<std::int32_t>(t.hits));
    w.put(static_cast<std::int32_t>(t.hit_streak));
    w.put(static_cast<std::int32_t>(t.age));
    write_obs(w, t.last_observation);
    w.put(static_cast<std::uint32_t>(t.observations.size()));
    for (const auto& [age, o] : t.observations) {
      w.put(static_cast<std::int32_t>(age));
      write_obs(w, o);
    }
    w.put(static_cast<std::uint8_t>(t.has_velocity));
    w.put(t.velocity_y);
    w.put(t.velocity_x);
    w.put(t.start_frame);
    w.put(t.score);
    w.put(static_cast<std::uint8_t>(t.radar_supported));
    write_votes(w, t.votes);
    w.put(static_cast<std::uint8_t>(t.radar.valid));
    w.put_matrix(t.radar.velocity_mps);
    w.put_matrix(t.radar.covariance);
    w.put(t.radar.last_update_frame);
    w.put(t.radar.updates);
    write_anchor(w, t.anchor);
    w.put(t.confidence);
    w.put(static_cast<std::uint8_t>(t.has_confidence_pre));
    w.put(t.confidence_pre);
    w.put(static_cast<std::uint8_t>(t.has_corner_velocity));
    for (const Direction& d : t.corner_velocity) {
      w.put(d[0]);
      w.put(d[1]);
    }
  }
  return w.take();
}

template <int M>
Status SortTracker<M>::restore(const std::vector<std::uint8_t>& bytes) {
  ByteReader r(bytes);
  std::uint32_t magic = 0, version = 0, kind = 0, frame = 0, n = 0;
  std::int32_t class_filter = 0;
  std::uint64_t last = 0;
  TrackerStats stats;
  if (!r.get(magic) || magic != kSnapshotMagic) return snapshot_error("not a tracker snapshot (bad magic)");
  if (!r.get(version) || version != kSnapshotVersion) return snapshot_error("unsupported version");
  if (!r.get(kind) || kind != static_cast<std::uint32_t>(kind_))
    return snapshot_error(std::string("written by another tracker kind, this one is ") + to_string(kind_));
  if (!r.get(class_filter) || class_filter != class_filter_)
    return snapshot_error("class of the sub-tracker differs");
  if (!r.get(frame) || !r.get(last) || !r.get(stats) || !r.get_count(n, 64))
    return snapshot_error("truncated header");
  std::vector<std::unique_ptr<Track>> trackers;
  for (std::uint32_t k = 0; k < n; ++k) {
    Track t;
    typename SortKalman<M>::Raw raw;
    std::uint8_t observed = 0, has_saved = 0, has_last_z = 0, has_velocity = 0, supported = 0,
                 radar_valid = 0;
    std::int32_t missing = 0, tsu = 0, hits = 0, streak = 0, age = 0;
    std::uint32_t n_obs = 0;
    bool ok = r.get(t.id) && r.get_matrix(raw.x) && r.get_matrix(raw.P) && r.get(observed) &&
              r.get(has_saved) && r.get_matrix(raw.saved_x) && r.get_matrix(raw.saved_P) &&
              r.get_matrix(raw.last_z) && r.get(missing) && r.get(has_last_z) && r.get(tsu) && r.get(hits) &&
              r.get(streak) && r.get(age) && read_obs(r, t.last_observation) && r.get_count(n_obs, 44);
    for (std::uint32_t o = 0; ok && o < n_obs; ++o) {
      std::int32_t obs_age = 0;
      Obs obs{};
      ok = r.get(obs_age) && read_obs(r, obs);
      t.observations[obs_age] = obs;
    }
    ok = ok && r.get(has_velocity) && r.get(t.velocity_y) && r.get(t.velocity_x) && r.get(t.start_frame) &&
         r.get(t.score) && r.get(supported) && read_votes(r, t.votes) && r.get(radar_valid) &&
         r.get_matrix(t.radar.velocity_mps) && r.get_matrix(t.radar.covariance) &&
         r.get(t.radar.last_update_frame) && r.get(t.radar.updates) && read_anchor(r, t.anchor);
    std::uint8_t has_pre = 0, has_corner = 0;
    ok = ok && r.get(t.confidence) && r.get(has_pre) && r.get(t.confidence_pre) && r.get(has_corner);
    for (Direction& d : t.corner_velocity)
      ok = ok && r.get(d[0]) && r.get(d[1]);
    t.has_confidence_pre = has_pre != 0;
    t.has_corner_velocity = has_corner != 0;
    if (!ok) return snapshot_error("truncated or corrupt track");
    if (t.id > last) return snapshot_error("track id above the id counter");
    raw.observed = observed != 0;
    raw.has_saved = has_saved != 0;
    raw.has_last_z = has_last_z != 0;
    raw.missing_since_obs = missing;
    t.kf.set_raw(raw);
    t.time_since_update = tsu;
    t.hits = hits;
    t.hit_streak = streak;
    t.age = age;
    t.has_velocity = has_velocity != 0;
    t.radar_supported = supported != 0;
    t.radar.valid = radar_valid != 0;
    trackers.push_back(std::make_unique<Track>(std::move(t)));
  }
  if (!r.at_end()) return snapshot_error("trailing bytes");
  frame_count_ = frame;
  ids_->last = std::max(ids_->last, last);
  stats_ = stats;
  trackers_ = std::move(trackers);
  return Status::ok();
}

}  // namespace

std::unique_ptr<Tracker> make_sort_tracker(const TrackerConfig& config, std::shared_ptr<IdCounter> ids,
                                           int class_filter) {
  if (config.kind == TrackerKind::kHybridSort)
    return std::make_unique<SortTracker<5>>(config, std::move(ids), class_filter);
  return std::make_unique<SortTracker<4>>(config, std::move(ids), class_filter);
}

}  // namespace usvt::track::detail
