#include "offline_mode.hpp"

#include <cstdio>
#include <utility>
#include <vector>

#include "usvt/cluster/clusterer.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/dataset/radar_csv.hpp"

namespace usvt::cluster::app {
namespace {

Status write_labels(const std::string& path, const std::vector<int>& labels) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) return error(StatusCode::kIoError, path + ": cannot write");
  for (const int label : labels)
    std::fprintf(out, "%d\n", label);
  if (std::fclose(out) != 0) return error(StatusCode::kIoError, path + ": write failed");
  return Status::ok();
}

Status write_features(const std::string& path, const std::vector<RadarCluster>& clusters) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) return error(StatusCode::kIoError, path + ": cannot write");
  std::fprintf(
      out,
      "id,point_count,centroid_x_m,centroid_y_m,centroid_z_m,range_m,azimuth_deg,mean_power_db,"
      "max_power_db,radial_velocity_mps,velocity_x_mps,velocity_y_mps,velocity_cov_xx,velocity_cov_xy,"
      "velocity_cov_yy,direction_deg,velocity_residual_mps,velocity_condition,azimuth_spread_deg,"
      "extent_length_m,extent_width_m,extent_yaw_deg,image_left_px,image_top_px,image_width_px,"
      "image_height_px,class_hint,flags\n");
  for (const RadarCluster& c : clusters) {
    std::fprintf(
        out,
        "%d,%u,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.4f,%.4f,%.4f,%.6g,%.6g,%.6g,%.3f,%.4f,%.6g,%.4f,%.4f,"
        "%.4f,%.3f,%.2f,%.2f,%.2f,%.2f,%d,%u\n",
        c.id, c.point_count, c.centroid_x_m, c.centroid_y_m, c.centroid_z_m, c.range_m, c.azimuth_deg,
        c.mean_power_db, c.max_power_db, c.radial_velocity_mps, c.velocity_x_mps, c.velocity_y_mps,
        c.velocity_cov[0], c.velocity_cov[1], c.velocity_cov[2], c.direction_deg, c.velocity_residual_mps,
        c.velocity_condition, c.azimuth_spread_deg, c.extent_length_m, c.extent_width_m, c.extent_yaw_deg,
        c.image_box.left, c.image_box.top, c.image_box.width, c.image_box.height, c.class_hint, c.flags);
  }
  if (std::fclose(out) != 0) return error(StatusCode::kIoError, path + ": write failed");
  return Status::ok();
}

// The CSV column a velocity feature reads, or nullptr for none.
const char* velocity_column(VelocityFeature velocity) {
  switch (velocity) {
    case VelocityFeature::kCompensated:
      return "comp_velocity";
    case VelocityFeature::kDoppler:
      return "doppler";
    case VelocityFeature::kNone:
      break;
  }
  return nullptr;
}

}  // namespace

Status run_offline(const OfflineOptions& options, const ClusterConfig& config) {
  auto& logger = usvt::log::get();
  // One reader for every tool (usvt-sync, usvt-run use it too): same header rules, plus the columns in
  // double precision so that DBSCAN sees what pandas + scikit-learn see in the same file.
  usvt::dataset::ParseReport report;
  usvt::dataset::RadarCsvDoubles doubles;
  auto scan = usvt::dataset::read_radar_csv(options.input_csv, {}, &report, &doubles);
  if (!scan) return scan.status();
  if (report.bad_rows() > 0) {
    // Skipped rows would shift every later label: refuse rather than write misaligned output.
    return error(StatusCode::kParseError,
                 options.input_csv + ": " + std::to_string(report.bad_rows()) +
                     " malformed rows; labels would not line up with the input rows:\n" + report.summary());
  }
  for (const std::string& message : report.messages())
    logger.warn("{}", message);  // unknown or duplicate columns, dropped labels
  if (const char* column = velocity_column(config.features.velocity);
      column != nullptr && !doubles.has_column(column)) {
    return error(StatusCode::kParseError,
                 options.input_csv + ":1: no column '" + column + "', which the velocity feature '" +
                     to_string(config.features.velocity) + "' reads (--velocity, a 4-value --weights or " +
                     "features.velocity)");
  }
  PreciseColumns precise;
  precise.x = std::move(doubles.x);
  precise.y = std::move(doubles.y);
  precise.z = std::move(doubles.z);
  precise.doppler = std::move(doubles.doppler);
  precise.comp_velocity = std::move(doubles.comp_velocity);
  Clusterer clusterer(config);
  const ScanClusters result = clusterer.cluster_points(scan->points, &precise, options.input_csv);
  clusterer.finish_sequence();
  USVT_RETURN_IF_ERROR(write_labels(options.labels_csv, result.labels));
  if (!options.features_csv.empty())
    USVT_RETURN_IF_ERROR(write_features(options.features_csv, result.clusters));
  const ClusterHealth& h = clusterer.health();
  const std::string counts = fmt::format(
      "{} points, {} clusters, {} noise, {} filtered (non-finite {}, range {}, fov {}, power {}, outliers "
      "{})",
      h.input_points, h.clusters, h.noise_points, result.filtered_points, h.non_finite_dropped, h.range_gated,
      h.fov_gated, h.power_gated, h.outliers_removed);
  if (h.input_points > 0 && result.filtered_points == h.input_points) {
    return error(StatusCode::kInvalidArgument,
                 options.input_csv + ": the pre-filters dropped every point, every label is -1 (" + counts +
                     "); labels written to " + options.labels_csv);
  }
  if (h.input_points > 0 && h.clusters == 0) {
    logger.warn("{}: every label is -1: {}", options.input_csv, counts);
  } else {
    logger.info("{}: {}", options.input_csv, counts);
  }
  return Status::ok();
}

}  // namespace usvt::cluster::app
