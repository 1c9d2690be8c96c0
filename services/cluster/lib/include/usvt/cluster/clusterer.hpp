#pragma once
// The cluster stage as a library: pre-filters, DBSCAN in the configured feature space, per-cluster features.
// No DDS here; the process around it feeds SyncedFrames and publishes FrameClusters.
//
//   auto cfg = usvt::cluster::load_cluster_config(reader, "cluster");
//   usvt::cluster::Clusterer clusterer(*cfg);
//   usvt::FrameClusters out = clusterer.process(synced_frame);
//   const auto& health = clusterer.health();   // cumulative counters

#include <cstdint>
#include <string>
#include <vector>

#include "usvt/cluster/cluster_config.hpp"
#include "usvt/cluster/dbscan.hpp"
#include "usvt/types/perception.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::cluster {

// Cumulative counters since construction (never reset by process()).
struct ClusterHealth {
  std::uint64_t frames = 0;
  std::uint64_t radar_less_frames = 0;
  std::uint64_t input_points = 0;
  std::uint64_t non_finite_dropped = 0;  // NaN/inf in x, y, z, power or the velocity feature
  std::uint64_t range_gated = 0;
  std::uint64_t fov_gated = 0;  // azimuth or elevation outside the gates
  std::uint64_t power_gated = 0;
  std::uint64_t outliers_removed = 0;  // statistical outlier removal
  std::uint64_t clustered_points = 0;  // points that ended in a cluster
  std::uint64_t noise_points = 0;      // DBSCAN noise among the points that passed the filters
  std::uint64_t clusters = 0;
  std::uint64_t velocity_ill_conditioned = 0;
  std::uint64_t borderline_scans = 0;  // scans that needed the sklearn KD-tree replica (pairs at ~eps)
  // Windows (filter.fov_warn_window_points) in which the field-of-view gate dropped more than
  // filter.fov_warn_fraction of the points; the first one of each sequence is also logged as a warning.
  std::uint64_t fov_warnings = 0;
};

// Double-precision copies of the coordinate columns, when the caller has them (the offline CSV mode): DBSCAN
// then sees exactly the values another tool reading the same file would. Sizes must match the points.
struct PreciseColumns {
  std::vector<double> x, y, z, doppler, comp_velocity;
};

// Result of one scan: labels per input point (input order; -1 = noise, filtered or dropped) and the clusters
// (cluster k has id k and holds the points labelled k).
struct ScanClusters {
  std::vector<int> labels;
  std::vector<RadarCluster> clusters;
  std::uint32_t input_points = 0;
  std::uint32_t filtered_points = 0;  // dropped as non-finite or removed by a pre-filter
};

class Clusterer {
 public:
  explicit Clusterer(const ClusterConfig& config);

  // Clusters the frame's radar points; the result is keyed by the camera frame (sequence, frame, stamp).
  [[nodiscard]] FrameClusters process(const SyncedFrame& frame);

  // Lower level, used by process() and the offline mode. `sequence` names the scans in the field-of-view
  // warning; a new name starts a new sequence (its own window and warning).
  [[nodiscard]] ScanClusters cluster_points(const std::vector<RadarPoint>& points,
                                            const PreciseColumns* precise = nullptr,
                                            const std::string& sequence = {});

  // Judges the field-of-view window still open (fewer than fov_warn_window_points points so far), as at the
  // end of a sequence; the offline mode calls it after its one scan.
  void finish_sequence();

  [[nodiscard]] const ClusterHealth& health() const { return health_; }
  [[nodiscard]] const ClusterConfig& config() const { return config_; }

 private:
  void start_sequence(const std::string& sequence);
  void judge_fov_window();

  ClusterConfig config_;
  ClusterHealth health_;
  // Field-of-view window of the current sequence.
  std::string sequence_;
  bool sequence_started_ = false;
  bool fov_warned_ = false;  // this sequence's warning was logged
  std::uint64_t window_points_ = 0;
  std::uint64_t window_fov_gated_ = 0;
  std::uint64_t sequence_scans_ = 0;
};

// Features of the cluster made of points[members] (see docs/cluster.md for each feature and its uncertainty).
[[nodiscard]] RadarCluster compute_cluster_features(const std::vector<RadarPoint>& points,
                                                    const std::vector<std::uint32_t>& members, int id,
                                                    const ClusterFeatureConfig& config);

}  // namespace usvt::cluster
