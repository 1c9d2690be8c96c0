#include "usvt/dataset/track_radar_csv.hpp"

#include <array>
#include <cmath>
#include <cstdio>

#include "text_util.hpp"
#include "usvt/dataset/fields.hpp"

namespace usvt::dataset {
namespace {

constexpr const char* kHeader =
    "frame,id,range_m,bearing_deg,x_m,y_m,velocity_x_mps,velocity_y_mps,east_m,north_m,velocity_east_mps,"
    "velocity_north_mps,speed_mps,course_deg,position_std_m,speed_std_mps,course_std_deg,latitude_deg,"
    "longitude_deg";
constexpr const char* kRadarOnlyHeader = "frame,id,range_m,bearing_deg,x_m,y_m,velocity_x_mps,velocity_y_mps";
constexpr std::size_t kColumns = 19;
constexpr std::size_t kRadarOnlyColumns = 8;
constexpr const char* kNames[kColumns] = {"frame",
                                          "id",
                                          "range_m",
                                          "bearing_deg",
                                          "x_m",
                                          "y_m",
                                          "velocity_x_mps",
                                          "velocity_y_mps",
                                          "east_m",
                                          "north_m",
                                          "velocity_east_mps",
                                          "velocity_north_mps",
                                          "speed_mps",
                                          "course_deg",
                                          "position_std_m",
                                          "speed_std_mps",
                                          "course_std_deg",
                                          "latitude_deg",
                                          "longitude_deg"};

void append_fixed(std::string& out, const char* format, double v) {
  char text[48];
  std::snprintf(text, sizeof text, format, v);
  out += ',';
  out += text;
}

// Reads fields [first, first + n) of `f` into `out`: true when all are numbers, false when all are empty;
// an error otherwise.
Expected<bool> read_group(const std::vector<std::string_view>& f, std::size_t first, std::size_t n,
                          double* const* out, const std::string& where) {
  std::size_t empty = 0;
  for (std::size_t k = first; k < first + n; ++k)
    empty += f[k].empty() ? 1U : 0U;
  if (empty == n) return false;
  for (std::size_t k = first; k < first + n; ++k) {
    double v = 0.0;
    if (!detail::parse_double(f[k], v) || !std::isfinite(v)) {
      return Status(StatusCode::kParseError, where + ": " + column_label(kNames[k], k + 1) + ": '" +
                                                 std::string(f[k]) + "' is not a finite number");
    }
    *out[k - first] = v;
  }
  return true;
}

}  // namespace

std::string format_track_radar_csv(const std::vector<TrackRadarRow>& rows) {
  std::string out = std::string(kHeader) + "\n";
  for (const TrackRadarRow& r : rows) {
    out += std::to_string(r.frame) + ',' + std::to_string(r.id);
    if (r.position_valid) {
      for (double v : {r.range_m, r.bearing_deg, r.x_m, r.y_m, r.velocity_x_mps, r.velocity_y_mps})
        append_fixed(out, "%.3f", v);
    } else {
      out += ",,,,,,";
    }
    const TrackWorld& w = r.world;
    if (w.valid) {
      for (double v : {w.east_m, w.north_m, w.velocity_east_mps, w.velocity_north_mps, w.speed_mps})
        append_fixed(out, "%.3f", v);
      append_fixed(out, "%.2f", w.course_deg);
      append_fixed(out, "%.3f", w.position_std_m);
      append_fixed(out, "%.3f", w.speed_std_mps);
      append_fixed(out, "%.2f", w.course_std_deg);
    } else {
      out += ",,,,,,,,,";
    }
    if (w.valid && w.geodetic_valid) {
      append_fixed(out, "%.8f", w.latitude_deg);
      append_fixed(out, "%.8f", w.longitude_deg);
    } else {
      out += ",,";
    }
    out += '\n';
  }
  return out;
}

Status write_track_radar_csv(const std::string& path, const std::vector<TrackRadarRow>& rows) {
  return detail::write_text_file(path, format_track_radar_csv(rows));
}

Expected<std::vector<TrackRadarRow>> parse_track_radar_csv(std::string_view text, const std::string& source) {
  detail::LineCursor lines(text);
  std::string_view line;
  std::vector<TrackRadarRow> rows;
  std::vector<std::string_view> f;
  std::size_t columns = 0;
  while (lines.next(line)) {
    const std::string where = detail::location(source, lines.line_number());
    if (columns == 0) {
      const std::string_view header = detail::trim(line);
      columns = header == kHeader ? kColumns : header == kRadarOnlyHeader ? kRadarOnlyColumns : 0;
      if (columns == 0) return Status(StatusCode::kParseError, where + ": not a track radar CSV header");
      continue;
    }
    if (detail::trim(line).empty()) continue;
    detail::split_fields(line, ',', f);
    if (f.size() != columns) {
      return Status(StatusCode::kParseError, where + ": expected " + std::to_string(columns) +
                                                 " fields, got " + std::to_string(f.size()));
    }
    TrackRadarRow r;
    std::int64_t frame = 0, id = 0;
    std::string why;
    if (!read_integral(f[0], {"frame", 1, 1, 4294967295LL}, frame, why) ||
        !read_integral(f[1], {"id", 2, 1, INT64_MAX}, id, why))
      return Status(StatusCode::kParseError, where + ": " + why);
    r.frame = static_cast<std::uint32_t>(frame);
    r.id = static_cast<std::uint64_t>(id);
    TrackWorld& w = r.world;
    double* radar[] = {&r.range_m, &r.bearing_deg, &r.x_m, &r.y_m, &r.velocity_x_mps, &r.velocity_y_mps};
    double* world[] = {&w.east_m,        &w.north_m,    &w.velocity_east_mps, &w.velocity_north_mps,
                       &w.speed_mps,     &w.course_deg, &w.position_std_m,    &w.speed_std_mps,
                       &w.course_std_deg};
    double* geodetic[] = {&w.latitude_deg, &w.longitude_deg};
    auto has_radar = read_group(f, 2, 6, radar, where);
    if (!has_radar) return has_radar.status();
    r.position_valid = *has_radar;
    if (columns == kColumns) {
      auto has_world = read_group(f, 8, 9, world, where);
      if (!has_world) return has_world.status();
      auto has_geodetic = read_group(f, 17, 2, geodetic, where);
      if (!has_geodetic) return has_geodetic.status();
      if (*has_geodetic && !*has_world)
        return Status(StatusCode::kParseError, where + ": latitude/longitude without the world state");
      w.valid = *has_world;
      w.geodetic_valid = *has_geodetic;
    }
    rows.push_back(r);
  }
  if (columns == 0) return Status(StatusCode::kParseError, source + ": empty (no header)");
  return rows;
}

Expected<std::vector<TrackRadarRow>> read_track_radar_csv(const std::string& path) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_track_radar_csv(*text, path);
}

}  // namespace usvt::dataset
