#pragma once
// Typed configuration of the cluster stage (deploy/config/cluster.yaml). Units in names; see docs/cluster.md.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "usvt/cluster/dbscan.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/status.hpp"

namespace usvt::cluster {

// Optional fourth DBSCAN coordinate.
enum class VelocityFeature { kNone, kCompensated, kDoppler };

// DBSCAN feature vector: (w_x x, w_y y, w_z z[, w_v v]) in the radar frame [m, m/s].
struct FeatureSpace {
  double weight_x = 1.0;
  double weight_y = 1.0;
  double weight_z = 1.0;
  VelocityFeature velocity = VelocityFeature::kNone;
  double weight_velocity = 1.0;  // [m per m/s]
};

struct OutlierFilterConfig {
  bool enabled = false;     // PCL StatisticalOutlierRemoval on x, y, z
  int mean_k = 8;           // neighbours for the mean distance
  double stddev_mul = 1.0;  // points whose mean distance > mean + stddev_mul * sigma are removed
};

// Pre-filters applied before clustering; a gate is off at its default.
struct PreFilterConfig {
  double min_range_m = 0.0;
  double max_range_m = std::numeric_limits<double>::infinity();
  double min_azimuth_deg = -180.0;  // on the point's azimuth column
  double max_azimuth_deg = 180.0;
  double min_elevation_deg = -90.0;
  double max_elevation_deg = 90.0;
  double min_power_db = -std::numeric_limits<double>::infinity();
  OutlierFilterConfig outlier;
  // A field-of-view gate narrower than the radar drops points without error: the stage warns (once per
  // sequence) and counts a window in ClusterHealth::fov_warnings when the gate dropped more than
  // fov_warn_fraction of a window's input points. A window is one scan, or consecutive scans of a sequence,
  // holding at least fov_warn_window_points points (the rest of a sequence forms its last window).
  double fov_warn_fraction = 0.2;              // (0, 1]
  std::uint32_t fov_warn_window_points = 100;  // >= 1
};

struct ClusterFeatureConfig {
  // 2D velocity fit v_r,i = cos(az_i) vx + sin(az_i) vy
  std::uint32_t velocity_min_points = 3;
  double velocity_min_azimuth_spread_deg = 2.0;
  double velocity_max_condition = 2000.0;  // of the 2x2 normal matrix
  // Image box: expand the projected points' box by these fractions of its height (radar under-covers hulls).
  double image_box_expand_top = 0.5;
  double image_box_expand_bottom = 0.1;
  double image_box_min_height_px = 4.0;
  // Class hint (ObjectClass) from size, power and speed; -1 below min points.
  std::uint32_t class_hint_min_points = 3;
  double boat_max_length_m = 8.0;
  double boat_max_mean_power_db = 13.0;
  double vessel_min_speed_mps = 1.8;
};

struct ClusterConfig {
  DbscanParams dbscan;
  FeatureSpace features;
  PreFilterConfig filter;
  ClusterFeatureConfig cluster_features;
};

// Reads the keys under `prefix` (e.g. "cluster": cluster.dbscan.eps, cluster.dbscan.min_points, ...; the full
// list is in docs/cluster.md). Required: dbscan.eps (> 0) and dbscan.min_points (>= 1). Every problem is also
// recorded in `reader` (so its finish() lists it); the returned error names the first offending key. Does not
// call reader.finish().
[[nodiscard]] Expected<ClusterConfig> load_cluster_config(config::ConfigReader& reader,
                                                          const std::string& prefix);

[[nodiscard]] const char* to_string(VelocityFeature v);
// "none", "comp" (or "comp_velocity") and "doppler", as features.velocity and usvt-cluster's --velocity take
// them; nullopt for anything else.
[[nodiscard]] std::optional<VelocityFeature> velocity_feature_from_string(std::string_view text);

// usvt-cluster's offline settings without --config: the DBSCAN settings of deploy/config/cluster.yaml
// (dbscan.eps 3.0, dbscan.min_points 5, features.weight_x/y/z 1.0/1.0/0.5) and every other key at its
// default, so no pre-filter (tests/unit/cluster checks them against the deployed file).
[[nodiscard]] ClusterConfig offline_defaults();

}  // namespace usvt::cluster
