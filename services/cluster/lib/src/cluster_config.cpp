#include "usvt/cluster/cluster_config.hpp"

#include <cmath>
#include <string>

namespace usvt::cluster {

const char* to_string(VelocityFeature v) {
  switch (v) {
    case VelocityFeature::kNone:
      return "none";
    case VelocityFeature::kCompensated:
      return "comp";
    case VelocityFeature::kDoppler:
      return "doppler";
  }
  return "none";
}

std::optional<VelocityFeature> velocity_feature_from_string(std::string_view text) {
  if (text == "none") return VelocityFeature::kNone;
  if (text == "comp" || text == "comp_velocity") return VelocityFeature::kCompensated;
  if (text == "doppler") return VelocityFeature::kDoppler;
  return std::nullopt;
}

ClusterConfig offline_defaults() {
  ClusterConfig c;
  c.dbscan.eps = 3.0;
  c.dbscan.min_samples = 5;
  c.features.weight_x = 1.0;
  c.features.weight_y = 1.0;
  c.features.weight_z = 0.5;
  return c;
}

Expected<ClusterConfig> load_cluster_config(config::ConfigReader& reader, const std::string& prefix) {
  config::Section in(reader, prefix);
  ClusterConfig c;

  c.dbscan.eps = in.required<double>("dbscan.eps");
  if (in.has("dbscan.eps") && !(c.dbscan.eps > 0.0 && std::isfinite(c.dbscan.eps))) {
    in.reject("dbscan.eps", "must be > 0 (got " + std::to_string(c.dbscan.eps) + ")");
  }
  const long min_points = in.required<long>("dbscan.min_points");
  if (in.has("dbscan.min_points") && min_points < 1) {
    in.reject("dbscan.min_points", "must be >= 1 (got " + std::to_string(min_points) + ")");
  }
  c.dbscan.min_samples = min_points < 1 ? 1 : static_cast<std::size_t>(min_points);

  FeatureSpace& f = c.features;
  f.weight_x = in.optional<double>("features.weight_x", f.weight_x);
  f.weight_y = in.optional<double>("features.weight_y", f.weight_y);
  f.weight_z = in.optional<double>("features.weight_z", f.weight_z);
  f.weight_velocity = in.optional<double>("features.weight_velocity", f.weight_velocity);
  for (const auto& [name, value] : {std::pair<const char*, double>{"features.weight_x", f.weight_x},
                                    {"features.weight_y", f.weight_y},
                                    {"features.weight_z", f.weight_z},
                                    {"features.weight_velocity", f.weight_velocity}}) {
    if (!(value >= 0.0 && std::isfinite(value))) in.reject(name, "must be a finite weight >= 0");
  }
  const std::string velocity = in.optional<std::string>("features.velocity", "none");
  if (const auto feature = velocity_feature_from_string(velocity)) {
    f.velocity = *feature;
  } else {
    in.reject("features.velocity", "must be none, comp or doppler (got '" + velocity + "')");
  }

  PreFilterConfig& g = c.filter;
  g.min_range_m = in.optional<double>("filter.min_range_m", g.min_range_m);
  g.max_range_m = in.optional<double>("filter.max_range_m", g.max_range_m);
  g.min_azimuth_deg = in.optional<double>("filter.min_azimuth_deg", g.min_azimuth_deg);
  g.max_azimuth_deg = in.optional<double>("filter.max_azimuth_deg", g.max_azimuth_deg);
  g.min_elevation_deg = in.optional<double>("filter.min_elevation_deg", g.min_elevation_deg);
  g.max_elevation_deg = in.optional<double>("filter.max_elevation_deg", g.max_elevation_deg);
  g.min_power_db = in.optional<double>("filter.min_power_db", g.min_power_db);
  if (!(g.min_range_m <= g.max_range_m)) in.reject("filter.max_range_m", "must be >= filter.min_range_m");
  if (!(g.min_azimuth_deg <= g.max_azimuth_deg)) {
    in.reject("filter.max_azimuth_deg", "must be >= filter.min_azimuth_deg");
  }
  if (!(g.min_elevation_deg <= g.max_elevation_deg)) {
    in.reject("filter.max_elevation_deg", "must be >= filter.min_elevation_deg");
  }
  in.require(!std::isnan(g.min_power_db), "filter.min_power_db", "must be a number");
  g.fov_warn_fraction = in.optional<double>("filter.fov_warn_fraction", g.fov_warn_fraction);
  g.fov_warn_window_points = in.optional<unsigned>("filter.fov_warn_window_points", g.fov_warn_window_points);
  if (!(g.fov_warn_fraction > 0.0 && g.fov_warn_fraction <= 1.0)) {
    in.reject("filter.fov_warn_fraction", "must be in (0, 1]");
  }
  if (g.fov_warn_window_points < 1) in.reject("filter.fov_warn_window_points", "must be >= 1");
  g.outlier.enabled = in.optional<bool>("filter.outlier.enabled", g.outlier.enabled);
  g.outlier.mean_k = in.optional<int>("filter.outlier.mean_k", g.outlier.mean_k);
  g.outlier.stddev_mul = in.optional<double>("filter.outlier.stddev_mul", g.outlier.stddev_mul);
  if (g.outlier.mean_k < 1) in.reject("filter.outlier.mean_k", "must be >= 1");
  if (!(g.outlier.stddev_mul >= 0.0)) in.reject("filter.outlier.stddev_mul", "must be >= 0");

  ClusterFeatureConfig& h = c.cluster_features;
  h.velocity_min_points =
      in.optional<unsigned>("cluster_features.velocity.min_points", h.velocity_min_points);
  h.velocity_min_azimuth_spread_deg = in.optional<double>("cluster_features.velocity.min_azimuth_spread_deg",
                                                          h.velocity_min_azimuth_spread_deg);
  h.velocity_max_condition =
      in.optional<double>("cluster_features.velocity.max_condition", h.velocity_max_condition);
  if (h.velocity_min_points < 3) in.reject("cluster_features.velocity.min_points", "must be >= 3");
  if (!(h.velocity_max_condition >= 1.0))
    in.reject("cluster_features.velocity.max_condition", "must be >= 1");
  h.image_box_expand_top =
      in.optional<double>("cluster_features.image_box.expand_top", h.image_box_expand_top);
  h.image_box_expand_bottom =
      in.optional<double>("cluster_features.image_box.expand_bottom", h.image_box_expand_bottom);
  h.image_box_min_height_px =
      in.optional<double>("cluster_features.image_box.min_height_px", h.image_box_min_height_px);
  if (!(h.image_box_expand_top >= 0.0)) in.reject("cluster_features.image_box.expand_top", "must be >= 0");
  if (!(h.image_box_expand_bottom >= 0.0))
    in.reject("cluster_features.image_box.expand_bottom", "must be >= 0");
  h.class_hint_min_points =
      in.optional<unsigned>("cluster_features.class_hint.min_points", h.class_hint_min_points);
  h.boat_max_length_m =
      in.optional<double>("cluster_features.class_hint.boat_max_length_m", h.boat_max_length_m);
  h.boat_max_mean_power_db =
      in.optional<double>("cluster_features.class_hint.boat_max_mean_power_db", h.boat_max_mean_power_db);
  h.vessel_min_speed_mps =
      in.optional<double>("cluster_features.class_hint.vessel_min_speed_mps", h.vessel_min_speed_mps);

  if (!in.ok()) return in.first_error();
  return c;
}

}  // namespace usvt::cluster
