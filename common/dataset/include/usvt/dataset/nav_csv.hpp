#pragma once
// GPS and IMU CSVs (one file per sequence, gps/<seq>.csv and imu/<seq>.csv; see layout.hpp), columns by
// header name with the same header rules and timestamp rule as radar_csv.hpp.
//   GPS: timestamp, latitude, longitude, number_of_satellites, altitude, true_north_heading,
//        magnetic_north_heading, ground_speed_kn, ground_speed_kph
//        required: timestamp, latitude, longitude. ground_speed_mps comes from kph (else kn). valid = finite
//        lat/lon and (no satellite column or satellites > 0).
//   IMU: timestamp, pitch, roll, yaw [deg], angular_velocity_x/y/z [rad/s], linear_velocity_x/y/z [m/s],
//        magnetic_field_x/y/z [uT]; required: timestamp, pitch, roll, yaw; absent optional columns read as 0.
// Rows are returned in file order (not sorted). Bad rows are skipped and reported.

#include <string>
#include <string_view>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::dataset {

Expected<std::vector<GpsFix>> parse_gps_csv(std::string_view text, const std::string& source,
                                            ParseReport* report = nullptr);
Expected<std::vector<GpsFix>> read_gps_csv(const std::string& path, ParseReport* report = nullptr);
std::string format_gps_csv(const std::vector<GpsFix>& fixes);
Status write_gps_csv(const std::string& path, const std::vector<GpsFix>& fixes);

Expected<std::vector<ImuSample>> parse_imu_csv(std::string_view text, const std::string& source,
                                               ParseReport* report = nullptr);
Expected<std::vector<ImuSample>> read_imu_csv(const std::string& path, ParseReport* report = nullptr);
std::string format_imu_csv(const std::vector<ImuSample>& samples);
Status write_imu_csv(const std::string& path, const std::vector<ImuSample>& samples);

}  // namespace usvt::dataset
