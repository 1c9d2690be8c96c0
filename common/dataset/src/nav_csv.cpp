#include "usvt/dataset/nav_csv.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "text_util.hpp"
#include "usvt/dataset/radar_csv.hpp"

namespace usvt::dataset {

namespace {

constexpr double kKnotToMps = 1852.0 / 3600.0;
constexpr double kKphToMps = 1.0 / 3.6;

// Reads a header-named CSV: calls on_row(values, present, line) with every column's value (NaN when absent or
// empty) for each row whose fields are all numbers; the timestamp column (spec 0) is parsed with the
// timestamp rule.
template <std::size_t N, typename OnRow>
Status read_named_csv(std::string_view text, const std::string& source,
                      const std::vector<detail::ColumnSpec>& specs, detail::ReportSink& sink, OnRow on_row) {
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
  auto roles_or = detail::resolve_header(line, specs, source, cursor.line_number(), sink);
  if (!roles_or) return roles_or.status();
  const std::vector<int>& roles = *roles_or;
  std::array<bool, N> present{};
  for (const int role : roles) {
    if (role >= 0) present[static_cast<std::size_t>(role)] = true;
  }
  std::vector<std::string_view> fields;
  while (cursor.next(line)) {
    if (detail::is_blank_or_comment(line)) continue;
    detail::split_fields(line, ',', fields);
    detail::drop_trailing_empty(fields, roles.size());
    if (fields.size() != roles.size()) {
      sink.bad(cursor.line_number(),
               "expected " + std::to_string(roles.size()) + " fields, got " + std::to_string(fields.size()));
      continue;
    }
    std::array<double, N> values{};
    values.fill(std::numeric_limits<double>::quiet_NaN());
    std::int64_t stamp_ns = 0;
    std::string why;
    for (std::size_t c = 0; c < roles.size() && why.empty(); ++c) {
      const int role = roles[c];
      if (role < 0) continue;
      const auto& spec = specs[static_cast<std::size_t>(role)];
      if (fields[c].empty()) {
        if (spec.required) why = std::string(spec.name) + ": empty";
        continue;
      }
      if (role == 0) {
        const TimestampParse stamp = parse_timestamp_ns(fields[c]);
        if (!stamp.ok) why = "timestamp: '" + std::string(fields[c]) + "' is not a timestamp";
        stamp_ns = stamp.ns;
        values[0] = 0.0;
        continue;
      }
      double value = 0.0;
      if (!detail::parse_double(fields[c], value)) {
        why = std::string(spec.name) + ": '" + std::string(fields[c]) + "' is not a number";
      } else if (spec.required && !std::isfinite(value)) {
        why = std::string(spec.name) + ": non-finite value '" + std::string(fields[c]) + "'";
      }
      values[static_cast<std::size_t>(role)] = value;
    }
    if (!why.empty()) {
      sink.bad(cursor.line_number(), why);
      continue;
    }
    on_row(stamp_ns, values, present);
  }
  return Status::ok();
}

enum GpsColumn : int {
  kGpsTimestamp,
  kLatitude,
  kLongitude,
  kSatellites,
  kAltitude,
  kTrueHeading,
  kMagneticHeading,
  kSpeedKn,
  kSpeedKph,
  kGpsColumnCount
};

const std::vector<detail::ColumnSpec>& gps_columns() {
  static const std::vector<detail::ColumnSpec> specs = {
      {"timestamp", "time", true},
      {"latitude", "lat", true},
      {"longitude", "lon", true},
      {"number_of_satellites", "satellites", false},
      {"altitude", "alt", false},
      {"true_north_heading", nullptr, false},
      {"magnetic_north_heading", nullptr, false},
      {"ground_speed_kn", nullptr, false},
      {"ground_speed_kph", nullptr, false},
  };
  return specs;
}

enum ImuColumn : int {
  kImuTimestamp,
  kPitch,
  kRoll,
  kYaw,
  kAngX,
  kAngY,
  kAngZ,
  kLinX,
  kLinY,
  kLinZ,
  kMagX,
  kMagY,
  kMagZ,
  kImuColumnCount
};

const std::vector<detail::ColumnSpec>& imu_columns() {
  static const std::vector<detail::ColumnSpec> specs = {
      {"timestamp", "time", true},
      {"pitch", nullptr, true},
      {"roll", nullptr, true},
      {"yaw", nullptr, true},
      {"angular_velocity_x", nullptr, false},
      {"angular_velocity_y", nullptr, false},
      {"angular_velocity_z", nullptr, false},
      {"linear_velocity_x", nullptr, false},
      {"linear_velocity_y", nullptr, false},
      {"linear_velocity_z", nullptr, false},
      {"magnetic_field_x", nullptr, false},
      {"magnetic_field_y", nullptr, false},
      {"magnetic_field_z", nullptr, false},
  };
  return specs;
}

double or_zero(double value) {
  return std::isfinite(value) ? value : 0.0;
}

}  // namespace

Expected<std::vector<GpsFix>> parse_gps_csv(std::string_view text, const std::string& source,
                                            ParseReport* report) {
  detail::ReportSink sink(report, source);
  std::vector<GpsFix> fixes;
  const Status status = read_named_csv<kGpsColumnCount>(
      text, source, gps_columns(), sink,
      [&](std::int64_t stamp_ns, const std::array<double, kGpsColumnCount>& v,
          const std::array<bool, kGpsColumnCount>& present) {
        GpsFix fix;
        fix.stamp_ns = stamp_ns;
        fix.latitude_deg = v[kLatitude];
        fix.longitude_deg = v[kLongitude];
        fix.altitude_m = or_zero(v[kAltitude]);
        const double satellites = v[kSatellites];
        fix.satellites =
            std::isfinite(satellites) && std::fabs(satellites) < 1e6 ? static_cast<int>(satellites) : 0;
        fix.true_heading_deg = or_zero(v[kTrueHeading]);
        fix.magnetic_heading_deg = or_zero(v[kMagneticHeading]);
        if (std::isfinite(v[kSpeedKph])) {
          fix.ground_speed_mps = v[kSpeedKph] * kKphToMps;
        } else if (std::isfinite(v[kSpeedKn])) {
          fix.ground_speed_mps = v[kSpeedKn] * kKnotToMps;
        }
        fix.valid = !present[kSatellites] || fix.satellites > 0;
        fixes.push_back(fix);
      });
  if (!status.is_ok()) return status;
  sink.good(fixes.size());
  return fixes;
}

Expected<std::vector<GpsFix>> read_gps_csv(const std::string& path, ParseReport* report) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_gps_csv(*text, path, report);
}

std::string format_gps_csv(const std::vector<GpsFix>& fixes) {
  std::string out =
      "timestamp,latitude,longitude,number_of_satellites,altitude,true_north_heading,magnetic_north_heading,"
      "ground_speed_kn,ground_speed_kph\n";
  out.reserve(out.size() + fixes.size() * 120);
  for (const auto& fix : fixes) {
    out += format_timestamp_s(fix.stamp_ns);
    out += ',';
    detail::append_double(out, fix.latitude_deg);
    out += ',';
    detail::append_double(out, fix.longitude_deg);
    out += ',';
    // An invalid fix is written with 0 satellites, which is how the reader recognises it.
    detail::append_int(out, fix.valid ? std::max(fix.satellites, 1) : 0);
    for (const double value : {fix.altitude_m, fix.true_heading_deg, fix.magnetic_heading_deg,
                               fix.ground_speed_mps / kKnotToMps, fix.ground_speed_mps / kKphToMps}) {
      out += ',';
      detail::append_double(out, value);
    }
    out += '\n';
  }
  return out;
}

Status write_gps_csv(const std::string& path, const std::vector<GpsFix>& fixes) {
  return detail::write_text_file(path, format_gps_csv(fixes));
}

Expected<std::vector<ImuSample>> parse_imu_csv(std::string_view text, const std::string& source,
                                               ParseReport* report) {
  detail::ReportSink sink(report, source);
  std::vector<ImuSample> samples;
  const Status status = read_named_csv<kImuColumnCount>(
      text, source, imu_columns(), sink,
      [&](std::int64_t stamp_ns, const std::array<double, kImuColumnCount>& v,
          const std::array<bool, kImuColumnCount>& present) {
        ImuSample sample;
        sample.stamp_ns = stamp_ns;
        sample.pitch_deg = v[kPitch];
        sample.roll_deg = v[kRoll];
        sample.yaw_deg = v[kYaw];
        for (int axis = 0; axis < 3; ++axis) {
          // A file without rate columns has unknown rates, not zero ones (camera-motion compensation
          // integrates them).
          const auto ang = static_cast<std::size_t>(kAngX + axis);
          sample.angular_velocity_radps[axis] =
              present[ang] ? or_zero(v[ang]) : std::numeric_limits<double>::quiet_NaN();
          sample.linear_velocity_mps[axis] = or_zero(v[static_cast<std::size_t>(kLinX + axis)]);
          sample.magnetic_field_ut[axis] = or_zero(v[static_cast<std::size_t>(kMagX + axis)]);
        }
        samples.push_back(sample);
      });
  if (!status.is_ok()) return status;
  sink.good(samples.size());
  return samples;
}

Expected<std::vector<ImuSample>> read_imu_csv(const std::string& path, ParseReport* report) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return parse_imu_csv(*text, path, report);
}

std::string format_imu_csv(const std::vector<ImuSample>& samples) {
  std::string out =
      "timestamp,pitch,roll,yaw,angular_velocity_x,angular_velocity_y,angular_velocity_z,linear_velocity_x,"
      "linear_velocity_y,linear_velocity_z,magnetic_field_x,magnetic_field_y,magnetic_field_z\n";
  out.reserve(out.size() + samples.size() * 200);
  for (const auto& s : samples) {
    out += format_timestamp_s(s.stamp_ns);
    for (const double value : {s.pitch_deg, s.roll_deg, s.yaw_deg}) {
      out += ',';
      detail::append_double(out, value);
    }
    for (const double* triple : {s.angular_velocity_radps, s.linear_velocity_mps, s.magnetic_field_ut}) {
      for (int axis = 0; axis < 3; ++axis) {
        out += ',';
        detail::append_double(out, triple[axis]);
      }
    }
    out += '\n';
  }
  return out;
}

Status write_imu_csv(const std::string& path, const std::vector<ImuSample>& samples) {
  return detail::write_text_file(path, format_imu_csv(samples));
}

}  // namespace usvt::dataset
