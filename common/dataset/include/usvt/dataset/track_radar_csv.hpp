#pragma once
// usvt-run's <seq>.radar.csv (fusion mode): per track row that has one, the track's radar position (its last
// cluster, radar frame) and its world-frame state (TrackOutput::world). One header line:
//   frame,id,range_m,bearing_deg,x_m,y_m,velocity_x_mps,velocity_y_mps,east_m,north_m,velocity_east_mps,
//   velocity_north_mps,speed_mps,course_deg,position_std_m,speed_std_mps,course_std_deg,latitude_deg,
//   longitude_deg
// then one row per (frame, id); a group of fields that is not known is empty (the radar position's six, the
// world state's nine, latitude / longitude's two). The 8-column header of older files (radar position only)
// reads too.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::dataset {

struct TrackRadarRow {
  std::uint32_t frame = 0;
  std::uint64_t id = 0;
  double range_m = 0.0, bearing_deg = 0.0, x_m = 0.0, y_m = 0.0;  // radar frame: x forward, y left
  double velocity_x_mps = 0.0, velocity_y_mps = 0.0;              // ego-compensated radar velocity
  bool position_valid = true;                                     // the six above are known
  TrackWorld world;
};

std::string format_track_radar_csv(const std::vector<TrackRadarRow>& rows);
// kIoError naming the file when it cannot be written completely.
[[nodiscard]] Status write_track_radar_csv(const std::string& path, const std::vector<TrackRadarRow>& rows);

// kParseError naming source:line and the column for an unknown header, a short row, a field that is not a
// number (or not finite), a frame or id that is not a positive integer, or a half-filled group.
[[nodiscard]] Expected<std::vector<TrackRadarRow>> parse_track_radar_csv(std::string_view text,
                                                                         const std::string& source);
// kNotFound when the file cannot be opened.
[[nodiscard]] Expected<std::vector<TrackRadarRow>> read_track_radar_csv(const std::string& path);

}  // namespace usvt::dataset
