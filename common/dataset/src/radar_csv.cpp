#include "usvt/dataset/radar_csv.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "text_util.hpp"

namespace usvt::dataset {

TimestampParse parse_timestamp_ns(std::string_view field) {
  TimestampParse result;
  if (field.empty()) return result;
  constexpr std::uint64_t kMaxNs = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  constexpr std::uint64_t kNsPerS = 1'000'000'000;
  std::size_t i = 0;
  const bool negative = field[0] == '-';
  if (field[0] == '-' || field[0] == '+') ++i;
  std::uint64_t whole = 0;
  std::size_t whole_digits = 0;
  while (i < field.size() && field[i] >= '0' && field[i] <= '9') {
    if (whole_digits >= 19) return result;  // beyond int64
    whole = whole * 10U + static_cast<std::uint64_t>(field[i] - '0');
    ++whole_digits;
    ++i;
  }
  const auto finish = [&](std::uint64_t ns) {
    result.ok = true;
    result.ns = negative ? -static_cast<std::int64_t>(ns) : static_cast<std::int64_t>(ns);
    return result;
  };
  if (i == field.size()) {
    if (whole_digits == 0) return result;
    // Integer: the magnitude decides the unit.
    std::uint64_t per_unit = 1;
    if (whole < 10'000'000'000ULL) {
      per_unit = kNsPerS;
    } else if (whole < 10'000'000'000'000ULL) {
      per_unit = 1'000'000;
    } else if (whole < 10'000'000'000'000'000ULL) {
      per_unit = 1'000;
    }
    if (whole > kMaxNs / per_unit) return result;
    return finish(whole * per_unit);
  }
  if (field[i] == '.') {
    ++i;
    std::uint64_t fraction = 0;
    std::size_t fraction_digits = 0;
    while (i < field.size() && field[i] >= '0' && field[i] <= '9') {
      if (fraction_digits < 9) {
        fraction = fraction * 10U + static_cast<std::uint64_t>(field[i] - '0');
        ++fraction_digits;
      }
      ++i;
    }
    if (i == field.size()) {
      if (whole_digits + fraction_digits == 0) return result;
      for (std::size_t d = fraction_digits; d < 9; ++d)
        fraction *= 10U;
      if (whole > (kMaxNs - fraction) / kNsPerS) return result;
      return finish(whole * kNsPerS + fraction);
    }
  }
  // Anything else (exponent notation): through a double, seconds.
  double seconds = 0.0;
  if (!detail::parse_double(field, seconds) || !std::isfinite(seconds) || std::fabs(seconds) >= 9.0e9)
    return result;
  result.ok = true;
  result.ns = static_cast<std::int64_t>(std::llround(seconds * 1e9));
  return result;
}

std::string format_timestamp_s(std::int64_t ns) {
  constexpr std::int64_t kNsPerS = 1'000'000'000;
  std::string out;
  // Written as sign, whole seconds, 9 fraction digits, so that parse_timestamp_ns reads back the same value.
  const bool negative = ns < 0;
  const std::uint64_t magnitude =
      negative ? 0ULL - static_cast<std::uint64_t>(ns) : static_cast<std::uint64_t>(ns);
  if (negative) out += '-';
  out += std::to_string(magnitude / kNsPerS);
  std::string fraction = std::to_string(magnitude % kNsPerS);
  out += '.';
  out.append(9 - fraction.size(), '0');
  out += fraction;
  return out;
}

namespace {

enum Column : int {
  kTimestamp,
  kRange,
  kDoppler,
  kAzimuth,
  kElevation,
  kPower,
  kX,
  kY,
  kZ,
  kCompHeight,
  kCompVelocity,
  kU,
  kV,
  kLabel,
  kInstance,
  kColumnCount
};

const std::vector<detail::ColumnSpec>& radar_columns() {
  static const std::vector<detail::ColumnSpec> specs = {
      {"timestamp", "time", false},
      {"range", nullptr, true},
      {"doppler", "velocity", true},
      {"azimuth", nullptr, true},
      {"elevation", nullptr, true},
      {"power", "rcs", true},
      {"x", nullptr, true},
      {"y", nullptr, true},
      {"z", nullptr, true},
      {"comp_height", nullptr, false},
      {"comp_velocity", nullptr, false},
      {"u", nullptr, false},
      {"v", nullptr, false},
      {"label", nullptr, false},
      {"instance", nullptr, false},
  };
  return specs;
}

const char* column_name(int column) {
  return radar_columns()[static_cast<std::size_t>(column)].name;
}

struct PendingPoint {
  int file_label = -1;
  bool has_label = false;
  std::size_t line = 0;
};

}  // namespace

bool RadarCsvDoubles::has_column(std::string_view canonical_name) const {
  return std::find(columns.begin(), columns.end(), canonical_name) != columns.end();
}

Expected<RadarScan> parse_radar_csv(std::string_view text, const std::string& source,
                                    const RadarCsvReadOptions& options, ParseReport* report,
                                    RadarCsvDoubles* doubles) {
  detail::ReportSink sink(report, source);
  RadarScan scan;
  scan.frame = detail::frame_from_file_name(source);
  detail::LineCursor cursor(text);
  std::string_view line;
  bool have_header = false;
  while (cursor.next(line)) {
    if (!detail::is_blank_or_comment(line)) {
      have_header = true;
      break;
    }
  }
  if (!have_header) return error(StatusCode::kParseError, source + ": empty file (no header line)");
  auto roles_or = detail::resolve_header(line, radar_columns(), source, cursor.line_number(), sink);
  if (!roles_or) return roles_or.status();
  const std::vector<int>& roles = *roles_or;
  const std::size_t columns = roles.size();
  std::array<bool, kColumnCount> present{};
  for (const int role : roles) {
    if (role >= 0) present[static_cast<std::size_t>(role)] = true;
  }
  // The double-precision columns, in the order of the Column enum from kRange to kCompVelocity.
  std::array<std::vector<double>*, kCompVelocity + 1> double_columns{};
  if (doubles != nullptr) {
    *doubles = RadarCsvDoubles{};
    for (const int role : roles) {
      if (role >= 0) doubles->columns.emplace_back(column_name(role));
    }
    double_columns = {nullptr,
                      &doubles->range,
                      &doubles->doppler,
                      &doubles->azimuth,
                      &doubles->elevation,
                      &doubles->power,
                      &doubles->x,
                      &doubles->y,
                      &doubles->z,
                      &doubles->comp_height,
                      &doubles->comp_velocity};
  }

  std::vector<std::string_view> fields;
  fields.reserve(columns + 2);
  std::vector<PendingPoint> pending;
  const std::size_t expected_rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  scan.points.reserve(expected_rows);
  pending.reserve(expected_rows);
  std::array<bool, kColumnCount> required{};
  for (std::size_t c = 0; c < required.size(); ++c)
    required[c] = radar_columns()[c].required;
  bool have_stamp = false;
  while (cursor.next(line)) {
    if (detail::is_blank_or_comment(line)) continue;
    const std::size_t line_number = cursor.line_number();
    detail::split_fields(line, ',', fields);
    detail::drop_trailing_empty(fields, columns);
    if (fields.size() != columns) {
      sink.bad(line_number,
               "expected " + std::to_string(columns) + " fields, got " + std::to_string(fields.size()));
      continue;
    }
    RadarPoint point;
    PendingPoint extra;
    extra.line = line_number;
    std::array<double, kColumnCount> values{};
    std::int64_t stamp_ns = 0;
    bool row_ok = true;
    bool has_stamp = false;
    std::string why;
    for (std::size_t c = 0; c < columns && row_ok; ++c) {
      const int role = roles[c];
      if (role < 0) continue;
      const std::string_view field = fields[c];
      if (role == kTimestamp) {
        if (field.empty()) continue;
        const TimestampParse stamp = parse_timestamp_ns(field);
        if (!stamp.ok) {
          why = "timestamp: '" + std::string(field) + "' is not a timestamp";
          row_ok = false;
        }
        stamp_ns = stamp.ns;
        has_stamp = true;
        continue;
      }
      double value = std::numeric_limits<double>::quiet_NaN();
      if (!field.empty() && !detail::parse_double(field, value)) {
        why = std::string(column_name(role)) + ": '" + std::string(field) + "' is not a number";
        row_ok = false;
      } else if (required[static_cast<std::size_t>(role)] && !std::isfinite(value)) {
        why = std::string(column_name(role)) + ": " +
              (field.empty() ? "empty" : "non-finite value '" + std::string(field) + "'");
        row_ok = false;
      } else if (std::isfinite(value) &&
                 std::fabs(value) > static_cast<double>(std::numeric_limits<float>::max()) &&
                 role != kInstance) {
        why = std::string(column_name(role)) + ": '" + std::string(field) + "' out of range";
        row_ok = false;
      }
      values[static_cast<std::size_t>(role)] = value;
    }
    if (!row_ok) {
      sink.bad(line_number, why);
      continue;
    }
    const auto f = [&](int role) { return static_cast<float>(values[static_cast<std::size_t>(role)]); };
    const auto finite = [&](int role) {
      return present[static_cast<std::size_t>(role)] && std::isfinite(values[static_cast<std::size_t>(role)]);
    };
    point.range_m = f(kRange);
    point.doppler_mps = f(kDoppler);
    point.azimuth_deg = f(kAzimuth);
    point.elevation_deg = f(kElevation);
    point.power_db = f(kPower);
    point.x_m = f(kX);
    point.y_m = f(kY);
    point.z_m = f(kZ);
    if (finite(kCompHeight)) {
      point.comp_height_m = f(kCompHeight);
      point.flags |= kPointHasCompHeight;
    }
    if (finite(kCompVelocity)) {
      point.comp_velocity_mps = f(kCompVelocity);
      point.flags |= kPointHasCompVelocity;
    }
    if (finite(kU) && finite(kV)) {
      point.u_px = f(kU);
      point.v_px = f(kV);
      point.flags |= kPointHasUv;
    }
    if (finite(kLabel)) {
      const double label = values[kLabel];
      if (label == std::floor(label) && std::fabs(label) < 32768.0) {
        extra.file_label = static_cast<int>(label);
        extra.has_label = true;
      } else {
        sink.warn(line_number, "label '" + std::to_string(label) + "' is not an integer, dropped");
      }
    }
    if (finite(kInstance)) {
      const double instance = values[kInstance];
      if (instance == std::floor(instance) && std::fabs(instance) <= 2147483647.0) {
        point.instance = static_cast<std::int32_t>(instance);
        point.flags |= kPointHasInstance;
      } else {
        sink.warn(line_number, "instance '" + std::to_string(instance) + "' is not an int32, dropped");
      }
    }
    if (has_stamp && !have_stamp) {
      scan.stamp_ns = stamp_ns;
      have_stamp = true;
    }
    scan.points.push_back(point);
    pending.push_back(extra);
    if (doubles != nullptr) {
      for (int role = kRange; role <= kCompVelocity; ++role) {
        const double value = present[static_cast<std::size_t>(role)]
                                 ? values[static_cast<std::size_t>(role)]
                                 : std::numeric_limits<double>::quiet_NaN();
        double_columns[static_cast<std::size_t>(role)]->push_back(value);
      }
    }
  }

  ClassNumbering numbering = options.label_numbering;
  if (numbering == ClassNumbering::kAuto) {
    std::vector<int> labels;
    for (const auto& p : pending) {
      if (p.has_label) labels.push_back(p.file_label);
    }
    numbering = detect_class_numbering(labels).numbering;
  }
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (!pending[i].has_label) continue;
    const auto mapped = class_from_file(pending[i].file_label, numbering);
    if (!mapped) {
      sink.warn(pending[i].line, "label " + std::to_string(pending[i].file_label) + " is not a class in " +
                                     to_string(numbering) + " numbering, dropped");
      continue;
    }
    scan.points[i].label = static_cast<std::int16_t>(*mapped);
    scan.points[i].flags |= kPointHasLabel;
  }
  sink.good(scan.points.size());
  return scan;
}

Expected<RadarScan> read_radar_csv(const std::string& path, const RadarCsvReadOptions& options,
                                   ParseReport* report, RadarCsvDoubles* doubles) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_radar_csv(*text, path, options, report, doubles);
}

std::string format_radar_csv(const RadarScan& scan, const RadarCsvWriteOptions& options) {
  const ClassNumbering numbering =
      options.label_numbering == ClassNumbering::kAuto ? ClassNumbering::kOneBased : options.label_numbering;
  std::uint16_t any = 0;
  for (const auto& p : scan.points)
    any = static_cast<std::uint16_t>(any | p.flags);
  const bool comp_height = (any & kPointHasCompHeight) != 0;
  const bool comp_velocity = (any & kPointHasCompVelocity) != 0;
  const bool uv = (any & kPointHasUv) != 0;
  const bool label = (any & kPointHasLabel) != 0;
  const bool instance = (any & kPointHasInstance) != 0;

  std::string out;
  out.reserve(64 + scan.points.size() * 120);
  if (options.write_index_column) out += ',';
  out += "timestamp,range,doppler,azimuth,elevation,";
  out += options.power_as_rcs ? "rcs" : "power";
  out += ",x,y,z";
  if (comp_height) out += ",comp_height";
  if (comp_velocity) out += ",comp_velocity";
  if (uv) out += ",u,v";
  if (label) out += ",label";
  if (instance) out += ",instance";
  out += '\n';
  const std::string stamp = format_timestamp_s(scan.stamp_ns);
  std::size_t index = 0;
  for (const auto& p : scan.points) {
    if (options.write_index_column) {
      detail::append_int(out, static_cast<std::int64_t>(index++));
      out += ',';
    }
    out += stamp;
    for (const float value :
         {p.range_m, p.doppler_mps, p.azimuth_deg, p.elevation_deg, p.power_db, p.x_m, p.y_m, p.z_m}) {
      out += ',';
      detail::append_float(out, value);
    }
    const auto optional = [&](bool column, std::uint16_t flag, float value) {
      if (!column) return;
      out += ',';
      if ((p.flags & flag) != 0) detail::append_float(out, value);
    };
    optional(comp_height, kPointHasCompHeight, p.comp_height_m);
    optional(comp_velocity, kPointHasCompVelocity, p.comp_velocity_mps);
    optional(uv, kPointHasUv, p.u_px);
    optional(uv, kPointHasUv, p.v_px);
    if (label) {
      out += ',';
      if ((p.flags & kPointHasLabel) != 0) detail::append_int(out, class_to_file(p.label, numbering));
    }
    if (instance) {
      out += ',';
      if ((p.flags & kPointHasInstance) != 0) detail::append_int(out, p.instance);
    }
    out += '\n';
  }
  return out;
}

Status write_radar_csv(const std::string& path, const RadarScan& scan, const RadarCsvWriteOptions& options) {
  return detail::write_text_file(path, format_radar_csv(scan, options));
}

}  // namespace usvt::dataset
