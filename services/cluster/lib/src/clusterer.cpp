#include "usvt/cluster/clusterer.hpp"

#include <cmath>

#include "outlier_filter.hpp"
#include "usvt/common/log.hpp"

namespace usvt::cluster {

Clusterer::Clusterer(const ClusterConfig& config) : config_(config) {}

FrameClusters Clusterer::process(const SyncedFrame& frame) {
  FrameClusters out;
  out.sequence = frame.sequence;
  out.frame = frame.frame;
  out.stamp_ns = frame.stamp_ns;
  out.radar_less = (frame.flags & kSyncRadarLess) != 0;
  if (out.radar_less) ++health_.radar_less_frames;
  ScanClusters scan = cluster_points(frame.points, nullptr, frame.sequence);
  out.input_points = scan.input_points;
  out.filtered_points = scan.filtered_points;
  out.clusters = std::move(scan.clusters);
  return out;
}

void Clusterer::start_sequence(const std::string& sequence) {
  if (sequence_started_ && sequence == sequence_) return;
  if (sequence_started_) judge_fov_window();
  sequence_ = sequence;
  sequence_started_ = true;
  fov_warned_ = false;
  window_points_ = 0;
  window_fov_gated_ = 0;
  sequence_scans_ = 0;
}

void Clusterer::finish_sequence() {
  judge_fov_window();
}

void Clusterer::judge_fov_window() {
  const std::uint64_t points = window_points_;
  const std::uint64_t gated = window_fov_gated_;
  window_points_ = 0;
  window_fov_gated_ = 0;
  if (points == 0) return;
  const double share = static_cast<double>(gated) / static_cast<double>(points);
  if (!(share > config_.filter.fov_warn_fraction)) return;
  ++health_.fov_warnings;
  if (fov_warned_) return;
  fov_warned_ = true;
  const PreFilterConfig& g = config_.filter;
  log::get().warn(
      "{}: the field-of-view gate (azimuth {} to {} deg, elevation {} to {} deg) dropped {} of {} points "
      "({:.1f}%) by scan {} of the sequence; a radar wider than the gate loses them: widen "
      "cluster.filter.min/max_azimuth_deg and min/max_elevation_deg to keep them (logged once per sequence; "
      "the health counter fov_warnings counts every such window)",
      sequence_.empty() ? std::string("radar scans") : sequence_, g.min_azimuth_deg, g.max_azimuth_deg,
      g.min_elevation_deg, g.max_elevation_deg, gated, points, 100.0 * share, sequence_scans_);
}

ScanClusters Clusterer::cluster_points(const std::vector<RadarPoint>& points, const PreciseColumns* precise,
                                       const std::string& sequence) {
  start_sequence(sequence);
  ++sequence_scans_;
  const std::size_t n = points.size();
  const std::uint64_t fov_gated_before = health_.fov_gated;
  if (precise != nullptr && (precise->x.size() != n || precise->y.size() != n || precise->z.size() != n ||
                             precise->doppler.size() != n || precise->comp_velocity.size() != n)) {
    precise = nullptr;  // mismatched columns: fall back to the points' own values
  }
  ++health_.frames;
  health_.input_points += n;
  const FeatureSpace& space = config_.features;
  const PreFilterConfig& gate = config_.filter;

  auto velocity_of = [&](std::size_t i) -> double {
    switch (space.velocity) {
      case VelocityFeature::kCompensated:
        return precise ? precise->comp_velocity[i] : points[i].comp_velocity_mps;
      case VelocityFeature::kDoppler:
        return precise ? precise->doppler[i] : points[i].doppler_mps;
      case VelocityFeature::kNone:
        break;
    }
    return 0.0;
  };

  // Pre-filters, in order: non-finite, range, field of view, power, statistical outliers.
  std::vector<std::uint32_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const RadarPoint& p = points[i];
    const double x = precise ? precise->x[i] : p.x_m;
    const double y = precise ? precise->y[i] : p.y_m;
    const double z = precise ? precise->z[i] : p.z_m;
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(p.power_db) ||
        !std::isfinite(velocity_of(i))) {
      ++health_.non_finite_dropped;
      continue;
    }
    if (!(p.range_m >= gate.min_range_m && p.range_m <= gate.max_range_m)) {
      ++health_.range_gated;
      continue;
    }
    if (!(p.azimuth_deg >= gate.min_azimuth_deg && p.azimuth_deg <= gate.max_azimuth_deg &&
          p.elevation_deg >= gate.min_elevation_deg && p.elevation_deg <= gate.max_elevation_deg)) {
      ++health_.fov_gated;
      continue;
    }
    if (!(p.power_db >= gate.min_power_db)) {
      ++health_.power_gated;
      continue;
    }
    kept.push_back(static_cast<std::uint32_t>(i));
  }
  if (gate.outlier.enabled && !kept.empty()) {
    std::vector<float> xyz;
    xyz.reserve(kept.size() * 3);
    for (const std::uint32_t i : kept)
      xyz.insert(xyz.end(), {points[i].x_m, points[i].y_m, points[i].z_m});
    const std::vector<std::uint8_t> keep = detail::statistical_outlier_keep(xyz, gate.outlier);
    std::size_t w = 0;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      if (keep[k] != 0) kept[w++] = kept[k];
    }
    health_.outliers_removed += kept.size() - w;
    kept.resize(w);
  }

  FeatureMatrix features;
  features.dims = space.velocity == VelocityFeature::kNone ? 3 : 4;
  features.values.reserve(kept.size() * features.dims);
  for (const std::uint32_t i : kept) {
    const RadarPoint& p = points[i];
    features.values.push_back((precise ? precise->x[i] : p.x_m) * space.weight_x);
    features.values.push_back((precise ? precise->y[i] : p.y_m) * space.weight_y);
    features.values.push_back((precise ? precise->z[i] : p.z_m) * space.weight_z);
    if (features.dims == 4) features.values.push_back(velocity_of(i) * space.weight_velocity);
  }
  const DbscanResult result = dbscan(features, config_.dbscan);
  if (result.search == NeighbourSearch::kSklearnKdTree) ++health_.borderline_scans;

  ScanClusters out;
  out.input_points = static_cast<std::uint32_t>(n);
  out.filtered_points = static_cast<std::uint32_t>(n - kept.size());
  out.labels.assign(n, -1);
  std::vector<std::vector<std::uint32_t>> members(static_cast<std::size_t>(result.num_clusters));
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const int label = result.labels[k];
    out.labels[kept[k]] = label;
    if (label >= 0) {
      members[static_cast<std::size_t>(label)].push_back(kept[k]);
      ++health_.clustered_points;
    } else {
      ++health_.noise_points;
    }
  }
  out.clusters.reserve(members.size());
  for (std::size_t c = 0; c < members.size(); ++c) {
    out.clusters.push_back(
        compute_cluster_features(points, members[c], static_cast<int>(c), config_.cluster_features));
    if ((out.clusters.back().flags & kClusterVelocityIllConditioned) != 0) ++health_.velocity_ill_conditioned;
  }
  health_.clusters += members.size();
  window_points_ += n;
  window_fov_gated_ += health_.fov_gated - fov_gated_before;
  if (window_points_ >= config_.filter.fov_warn_window_points) judge_fov_window();
  return out;
}

}  // namespace usvt::cluster
