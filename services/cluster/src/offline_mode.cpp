#include "offline_mode.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "usvt/cluster/clusterer.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/dataset/radar_csv.hpp"

namespace usvt::cluster::app {
namespace {

// Header name as the dataset reader matches it: trimmed, lower case, unit suffix "(...)" dropped.
std::string column_name(std::string s) {
  const auto paren = s.find('(');
  if (paren != std::string::npos) s.erase(paren);
  const auto first = s.find_first_not_of(" \t\r\"");
  const auto last = s.find_last_not_of(" \t\r\"");
  s = first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return s;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ','))
    fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double parse_double_or_nan(const std::string& field) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin) return std::nan("");
  return v;
}

// The coordinate columns again, in double precision, row by row as in the file (the dataset reader keeps
// float).
Expected<PreciseColumns> read_precise_columns(const std::string& path) {
  std::ifstream in(path);
  if (!in) return error(StatusCode::kNotFound, path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return error(StatusCode::kParseError, path + ":1: empty file");
  const std::vector<std::string> header = split_fields(line);
  int ix = -1, iy = -1, iz = -1, idop = -1, icomp = -1;
  for (std::size_t k = 0; k < header.size(); ++k) {
    const std::string name = column_name(header[k]);
    const int col = static_cast<int>(k);
    if (name == "x") ix = col;
    if (name == "y") iy = col;
    if (name == "z") iz = col;
    if (name == "doppler") idop = col;
    if (name == "comp_velocity") icomp = col;
  }
  if (ix < 0 || iy < 0 || iz < 0)
    return error(StatusCode::kParseError, path + ":1: missing x, y or z column");
  PreciseColumns c;
  auto get = [](const std::vector<std::string>& f, int col) {
    return col >= 0 && static_cast<std::size_t>(col) < f.size()
               ? parse_double_or_nan(f[static_cast<std::size_t>(col)])
               : std::nan("");
  };
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> f = split_fields(line);
    c.x.push_back(get(f, ix));
    c.y.push_back(get(f, iy));
    c.z.push_back(get(f, iz));
    c.doppler.push_back(get(f, idop));
    c.comp_velocity.push_back(get(f, icomp));
  }
  return c;
}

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

}  // namespace

Status run_offline(const OfflineOptions& options, const ClusterConfig& config) {
  auto& logger = usvt::log::get();
  usvt::dataset::ParseReport report;
  auto scan = usvt::dataset::read_radar_csv(options.input_csv, {}, &report);
  if (!scan) return scan.status();
  if (report.bad_rows() > 0) {
    // Skipped rows would shift every later label: refuse rather than write misaligned output.
    return error(StatusCode::kParseError,
                 options.input_csv + ": " + std::to_string(report.bad_rows()) +
                     " malformed rows; labels would not line up with the input rows:\n" + report.summary());
  }
  auto precise = read_precise_columns(options.input_csv);
  if (!precise) return precise.status();
  if (precise->x.size() != scan->points.size()) {
    return error(StatusCode::kParseError, options.input_csv + ": " + std::to_string(precise->x.size()) +
                                              " data rows but the radar reader accepted " +
                                              std::to_string(scan->points.size()));
  }
  Clusterer clusterer(config);
  const ScanClusters result = clusterer.cluster_points(scan->points, &*precise);
  USVT_RETURN_IF_ERROR(write_labels(options.labels_csv, result.labels));
  if (!options.features_csv.empty())
    USVT_RETURN_IF_ERROR(write_features(options.features_csv, result.clusters));
  const ClusterHealth& h = clusterer.health();
  logger.info(
      "{}: {} points, {} clusters, {} noise, {} filtered (non-finite {}, range {}, fov {}, power {}, "
      "outliers {})",
      options.input_csv, h.input_points, h.clusters, h.noise_points, result.filtered_points,
      h.non_finite_dropped, h.range_gated, h.fov_gated, h.power_gated, h.outliers_removed);
  return Status::ok();
}

}  // namespace usvt::cluster::app
