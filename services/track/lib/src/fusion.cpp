#include "usvt/track/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "usvt/geometry/iou.hpp"

namespace usvt::track {
namespace {

bool anchor_cluster_usable(const RadarCluster& cl, const FusionConfig& config) {
  return (cl.flags & kClusterImageBoxValid) != 0 && cl.point_count >= config.min_point_count &&
         std::isfinite(cl.range_m) && cl.range_m > 0.0 && std::isfinite(cl.image_box.center_x()) &&
         std::isfinite(cl.image_box.center_y());
}

double steps_to_seconds(std::uint32_t steps, double rate_hz) {
  return rate_hz > 0.0 ? static_cast<double>(steps) / rate_hz : static_cast<double>(steps);
}

std::uint32_t since(std::uint32_t frame, std::uint32_t then) {
  return frame > then ? frame - then : 0U;
}

// The range is not extrapolated: differences of cluster ranges one frame apart are dominated by which part
// of a hull the points came from (a first version smoothed them into a rate and broke tracks of long ships);
// the gate grows with the time since the last cluster instead.
const FrameGeometry& geometry_of(const FusionStep& step) {
  static const FrameGeometry radar_frame;
  return step.geometry != nullptr ? *step.geometry : radar_frame;
}

void take_cluster_position(RadarAnchor& a, const RadarCluster& cl, const FusionStep& step,
                           const FusionConfig& config) {
  const FrameGeometry& geo = geometry_of(step);
  world_filter_observe(a.world, to_state_frame(geo, cl.centroid_x_m, cl.centroid_y_m), cl.range_m, step.frame,
                       step.rate_hz, geo.frame, config);
  a.valid = true;
  a.radar_frame = step.frame;
  a.range_m = cl.range_m;
  a.azimuth_deg = cl.azimuth_deg;
  a.x_m = cl.centroid_x_m;
  a.y_m = cl.centroid_y_m;
}

// The range gate of an anchor `dt` seconds after its last cluster.
double range_gate_after(const RadarAnchor& a, double dt, const FusionConfig& config) {
  return config.range_gate_m + config.range_gate_frac * a.range_m + config.range_gate_rate_mps * dt;
}

// The track's last camera box size at `range_m` (0 x 0 when unknown).
BoxTlwh camera_size_at(const RadarAnchor& a, double range_m) {
  if (!(a.camera_range_m > 0.0 && range_m > 0.0 && a.camera_width_px > 0.0)) return {};
  const double ratio = std::clamp(a.camera_range_m / range_m, 0.5, 2.0);
  return {0.0, 0.0, a.camera_width_px * ratio, a.camera_height_px * ratio};
}

// Per row, its column in the pairs (cost, row, column) taken by increasing cost (ties: lower row, then lower
// column), each row and column once; -1 for a row without one.
std::vector<int> greedy_pairs(std::vector<std::tuple<double, std::size_t, std::size_t>>& pairs,
                              std::size_t rows, std::size_t columns) {
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> out(rows, -1);
  std::vector<char> used(columns, 0);
  for (const auto& [cost, row, column] : pairs) {
    (void)cost;
    if (out[row] >= 0 || used[column] != 0) continue;
    out[row] = static_cast<int>(column);
    used[column] = 1;
  }
  return out;
}

}  // namespace

int fusion_steps(double seconds, double rate_hz) {
  if (!(seconds > 0.0)) return 0;
  const double steps = std::round(seconds * (rate_hz > 0.0 ? rate_hz : 1.0));
  return steps > 1.0e9 ? 1000000000 : std::max(1, static_cast<int>(steps));
}

void anchor_observe_camera(RadarAnchor& anchor, const BoxTlwh& box, const RadarCluster* cluster,
                           const FusionStep& step, const FusionConfig& config) {
  anchor.camera_frame = step.frame;
  anchor.coast_steps = 0;
  anchor.camera_width_px = box.width;
  anchor.camera_height_px = box.height;
  if (cluster == nullptr || !anchor_cluster_usable(*cluster, config)) {
    // The size belongs to a range only when the same update measured it.
    anchor.camera_range_m = 0.0;
    return;
  }
  take_cluster_position(anchor, *cluster, step, config);
  anchor.camera_range_m = cluster->range_m;
  anchor.height_valid = std::isfinite(cluster->centroid_z_m);
  anchor.height_m = anchor.height_valid ? cluster->centroid_z_m : 0.0;
  const double du = box.center_x() - cluster->image_box.center_x();
  const double dv = box.center_y() - cluster->image_box.center_y();
  if (!anchor.offset_valid) {
    anchor.offset_u_px = du;
    anchor.offset_v_px = dv;
    anchor.offset_valid = true;
  } else {
    anchor.offset_u_px += config.offset_smoothing * (du - anchor.offset_u_px);
    anchor.offset_v_px += config.offset_smoothing * (dv - anchor.offset_v_px);
  }
}

void anchor_observe_radar(RadarAnchor& anchor, const RadarCluster& cluster, const FusionStep& step,
                          const FusionConfig& config) {
  take_cluster_position(anchor, cluster, step, config);
  ++anchor.coast_steps;
}

bool anchor_range_consistent(const RadarAnchor& anchor, double range_m, std::uint32_t frame, double rate_hz,
                             const FusionConfig& config) {
  if (!anchor.valid || !std::isfinite(range_m)) return true;
  const double dt = steps_to_seconds(since(frame, anchor.radar_frame), rate_hz);
  if (dt > config.coast_max_s + 1e-9) return true;
  const double predicted = anchor.range_m;
  const double gate =
      config.range_gate_m + config.range_gate_frac * predicted + config.range_gate_rate_mps * dt;
  return std::abs(range_m - predicted) <= gate;
}

bool anchor_may_coast(const RadarAnchor& anchor, std::uint32_t frame, double rate_hz,
                      const FusionConfig& config) {
  const double limit_s = std::max(config.coast_max_s, config.coast_hidden_max_s);
  return anchor.camera_frame > 0 &&
         since(frame, anchor.camera_frame) <= static_cast<std::uint32_t>(fusion_steps(limit_s, rate_hz));
}

bool anchor_hidden(const RadarAnchor& anchor, std::uint32_t frame, double rate_hz,
                   const FusionConfig& config) {
  return anchor.camera_frame > 0 && since(frame, anchor.camera_frame) >
                                        static_cast<std::uint32_t>(fusion_steps(config.coast_max_s, rate_hz));
}

bool anchor_may_hold(const RadarAnchor& anchor, std::uint32_t frame, double rate_hz,
                     const FusionConfig& config) {
  return anchor.valid && anchor_may_coast(anchor, frame, rate_hz, config) &&
         since(frame, anchor.radar_frame) <=
             static_cast<std::uint32_t>(fusion_steps(config.radar_gap_s, rate_hz));
}

std::vector<int> match_anchor_clusters(const std::vector<AnchorQuery>& queries,
                                       const std::vector<RadarCluster>& clusters,
                                       const std::vector<char>& taken, const FusionStep& step,
                                       const FusionConfig& fusion, const RcmConfig& rcm) {
  const std::uint32_t frame = step.frame;
  const double rate_hz = step.rate_hz;
  const FrameGeometry& geo = geometry_of(step);
  // (normalised distance, query, cluster) of every admissible pair.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const AnchorQuery& query = queries[q];
    if (query.anchor == nullptr || !query.anchor->valid) continue;
    const RadarAnchor& a = *query.anchor;
    if (a.world.updates < fusion.coast_min_updates) continue;
    const double cx = query.predicted.center_x();
    const double cy = query.predicted.center_y();
    const double half_u =
        0.5 * query.predicted.width + fusion.image_gate * query.predicted.width + fusion.image_gate_pad_px;
    const double half_v =
        0.5 * query.predicted.height + fusion.image_gate * query.predicted.height + fusion.image_gate_pad_px;
    const double dt = steps_to_seconds(since(frame, a.radar_frame), rate_hz);
    const double predicted_range = a.range_m;
    const double range_gate = range_gate_after(a, dt, fusion);
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      const RadarCluster& cl = clusters[c];
      if ((c < taken.size() && taken[c] != 0) || !anchor_cluster_usable(cl, fusion) ||
          !anchor_height_consistent(a, cl, fusion))
        continue;
      const double du = cl.image_box.center_x() + (a.offset_valid ? a.offset_u_px : 0.0) - cx;
      const double dv = cl.image_box.center_y() + (a.offset_valid ? a.offset_v_px : 0.0) - cy;
      if (std::abs(du) > half_u || std::abs(dv) > half_v) continue;
      const double dr = std::abs(cl.range_m - predicted_range);
      if (dr > range_gate) continue;
      if (fusion.position_gate &&
          world_filter_distance(a.world, to_state_frame(geo, cl.centroid_x_m, cl.centroid_y_m), cl.range_m,
                                frame, rate_hz, geo.frame, fusion) > fusion.position_gate_chi2)
        continue;
      double velocity_term = 0.0;
      if (query.velocity != nullptr) {
        const RadarEvidence ev = evidence_from_cluster(cl, static_cast<int>(c), rcm);
        const double d = ev.valid ? radar_mahalanobis(*query.velocity, ev, frame, rcm) : -1.0;
        if (d >= 0.0 && std::isfinite(d)) {
          velocity_term = normalize_radar_distance(d, ev.degrees_of_freedom(), rcm);
          if (velocity_term > rcm.theta_rcm) continue;  // radar-inconsistent: refused
        }
      }
      const double cost = (du / half_u) * (du / half_u) + (dv / half_v) * (dv / half_v) +
                          (dr / range_gate) * (dr / range_gate) + velocity_term;
      pairs.emplace_back(cost, q, c);
    }
  }
  return greedy_pairs(pairs, queries.size(), clusters.size());
}

std::vector<int> match_anchor_clusters_detections_first(const std::vector<AnchorQuery>& queries,
                                                        const std::vector<RadarCluster>& clusters,
                                                        const std::vector<char>& taken,
                                                        const std::vector<char>& backing,
                                                        const FusionStep& step, const FusionConfig& fusion,
                                                        const RcmConfig& rcm) {
  if (!fusion.detections_first) return match_anchor_clusters(queries, clusters, taken, step, fusion, rcm);
  std::vector<char> first_pass(clusters.size(), 1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    first_pass[c] = (c < taken.size() && taken[c] != 0) || c >= backing.size() || backing[c] == 0 ? 1 : 0;
  std::vector<int> found = match_anchor_clusters(queries, clusters, first_pass, step, fusion, rcm);
  std::vector<char> second_pass(clusters.size(), 0);
  for (std::size_t c = 0; c < clusters.size() && c < taken.size(); ++c)
    second_pass[c] = taken[c];
  std::vector<AnchorQuery> rest = queries;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    if (found[q] < 0) continue;
    second_pass[static_cast<std::size_t>(found[q])] = 1;
    rest[q].anchor = nullptr;  // has its cluster
  }
  const std::vector<int> coasting = match_anchor_clusters(rest, clusters, second_pass, step, fusion, rcm);
  for (std::size_t q = 0; q < queries.size(); ++q)
    if (found[q] < 0) found[q] = coasting[q];
  return found;
}

std::vector<int> refind_coasting_pairs(const std::vector<BoxTlwh>& tracks,
                                       const std::vector<BoxTlwh>& detections, const FusionConfig& config) {
  if (!(config.refind_min_iou > 0.0)) return std::vector<int>(tracks.size(), -1);
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // (-IoU, track, detection)
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    for (std::size_t d = 0; d < detections.size(); ++d) {
      const double overlap =
          geometry::iou_plain(geometry::to_tlbr(tracks[t]), geometry::to_tlbr(detections[d]));
      if (overlap >= config.refind_min_iou && relaxed_size_compatible(detections[d], tracks[t], config))
        pairs.emplace_back(-overlap, t, d);
    }
  }
  return greedy_pairs(pairs, tracks.size(), detections.size());
}

bool anchor_height_consistent(const RadarAnchor& anchor, const RadarCluster& cluster,
                              const FusionConfig& config) {
  if (!(config.height_gate_m > 0.0) || !anchor.height_valid) return true;
  const double gate = std::max(config.height_gate_m, config.height_gate_frac * cluster.range_m);
  return std::isfinite(cluster.centroid_z_m) && std::abs(cluster.centroid_z_m - anchor.height_m) <= gate;
}

bool anchor_revivable(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config) {
  return config.revive_max_s > 0.0 && anchor.valid && anchor.world.frame == StateFrame::kEnu &&
         anchor.world.updates >= config.coast_min_updates &&
         since(step.frame, anchor.radar_frame) <=
             static_cast<std::uint32_t>(fusion_steps(config.revive_max_s, step.rate_hz));
}

std::vector<int> revive_lost_pairs(const std::vector<ReviveQuery>& queries,
                                   const std::vector<ReviveCandidate>& candidates, const FusionStep& step,
                                   const FusionConfig& config) {
  std::vector<int> none(queries.size(), -1);
  const FrameGeometry& geo = geometry_of(step);
  if (!(config.revive_max_s > 0.0) || geo.frame != StateFrame::kEnu) return none;
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // (distance, query, candidate)
  std::vector<int> gates(candidates.size(), 0);                     // lost tracks whose gate holds it
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const RadarAnchor* a = queries[q].anchor;
    if (a == nullptr || !anchor_revivable(*a, step, config)) continue;
    const std::uint32_t age = since(step.frame, a->radar_frame);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const RadarCluster* cl = candidates[c].cluster;
      if (cl == nullptr || !anchor_cluster_usable(*cl, config) || !anchor_height_consistent(*a, *cl, config))
        continue;
      const double d =
          world_filter_distance(a->world, to_state_frame(geo, cl->centroid_x_m, cl->centroid_y_m),
                                cl->range_m, step.frame, step.rate_hz, geo.frame, config);
      if (d < 0.0 || d > config.revive_gate_chi2) continue;
      ++gates[c];
      if (std::abs(cl->range_m - a->range_m) >
          range_gate_after(*a, steps_to_seconds(age, step.rate_hz), config))
        continue;
      // The last camera box at the cluster's range; as it was when that update had no cluster (the range
      // gate bounds the change).
      BoxTlwh expected = camera_size_at(*a, cl->range_m);
      if (!(expected.width > 0.0)) expected = {0.0, 0.0, a->camera_width_px, a->camera_height_px};
      if (!relaxed_size_compatible(candidates[c].box, expected, config)) continue;
      pairs.emplace_back(d, q, c);
    }
  }
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&gates](const auto& p) { return gates[std::get<2>(p)] > 1; }),
              pairs.end());
  return greedy_pairs(pairs, queries.size(), candidates.size());
}

BoxTlwh anchor_coast_box(const RadarAnchor& anchor, const RadarCluster& cluster, const BoxTlwh& predicted) {
  const BoxTlwh size = camera_size_at(anchor, cluster.range_m);
  const double w = size.width > 0.0 ? size.width : predicted.width;
  const double h = size.width > 0.0 ? size.height : predicted.height;
  const double cx = cluster.image_box.center_x() + (anchor.offset_valid ? anchor.offset_u_px : 0.0);
  const double cy = cluster.image_box.center_y() + (anchor.offset_valid ? anchor.offset_v_px : 0.0);
  return {cx - 0.5 * w, cy - 0.5 * h, w, h};
}

bool coast_holds(const BoxTlwh& coast_box, const BoxTlwh& predicted, const FusionConfig& config) {
  if (!(config.coast_hold_iou > 0.0)) return false;
  return geometry::iou_plain(geometry::to_tlbr(coast_box), geometry::to_tlbr(predicted)) <
         config.coast_hold_iou;
}

void anchor_fill_output(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config,
                        TrackOutput& out) {
  world_filter_fill(anchor.world, step.frame, step.rate_hz, geometry_of(step), config, out.world);
  if (!anchor.valid || since(step.frame, anchor.radar_frame) >
                           static_cast<std::uint32_t>(fusion_steps(config.coast_max_s, step.rate_hz)))
    return;
  out.radar_position_valid = true;
  out.range_m = anchor.range_m;
  out.bearing_deg = anchor.azimuth_deg;
  out.radar_x_m = anchor.x_m;
  out.radar_y_m = anchor.y_m;
}

bool relaxed_size_compatible(const BoxTlwh& detection, const BoxTlwh& predicted, const FusionConfig& config) {
  const double r = config.relaxed_max_size_ratio;
  if (!(detection.width > 0.0 && detection.height > 0.0 && predicted.width > 0.0 && predicted.height > 0.0))
    return false;
  const double rw = detection.width / predicted.width;
  const double rh = detection.height / predicted.height;
  return rw <= r && rw >= 1.0 / r && rh <= r && rh >= 1.0 / r;
}

bool relaxed_offset_consistent(const BoxTlwh& detection, const BoxTlwh& predicted, const RadarAnchor& anchor,
                               const RadarCluster& cluster, const FusionConfig& config) {
  if (!(config.relaxed_offset_gate > 0.0) || !anchor.offset_valid) return true;
  const double du = detection.center_x() - (cluster.image_box.center_x() + anchor.offset_u_px);
  const double dv = detection.center_y() - (cluster.image_box.center_y() + anchor.offset_v_px);
  return std::abs(du) <= config.relaxed_offset_gate * predicted.width &&
         std::abs(dv) <= config.relaxed_offset_gate * predicted.height;
}

bool relaxed_unshared(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config) {
  if (!(config.relaxed_shared_s > 0.0) || anchor.shared_frame == 0) return true;
  return static_cast<std::int64_t>(step.frame) - static_cast<std::int64_t>(anchor.shared_frame) >
         fusion_steps(config.relaxed_shared_s, step.rate_hz);
}

bool coast_shared_held(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config) {
  return config.shared_hold && !relaxed_unshared(anchor, step, config);
}

}  // namespace usvt::track
