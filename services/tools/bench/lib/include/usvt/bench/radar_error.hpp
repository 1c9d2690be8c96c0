#pragma once
// How far the trackers' radar positions (fusion mode, TrackOutput::radar_position_valid) are from where the
// simulated targets really are (gt/radar_truth.csv, written by usvt-sim), by range bin. A track row is paired
// with the gt row of its frame it overlaps most (IoU >= 0.5, each gt row once, highest IoU first).

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/pipeline/runner.hpp"

namespace usvt::bench {

inline constexpr int kRadarErrorBins = 4;  // true range 0-50, 50-100, 100-150, >= 150 m

struct RadarTruthRow {
  double x_m = 0.0, y_m = 0.0, range_m = 0.0;  // radar frame
  bool world = false;                          // the columns below are present
  double latitude_deg = 0.0, longitude_deg = 0.0, speed_mps = 0.0, course_deg = 0.0;
};

struct RadarTruth {
  bool present = false;                                                // the file exists
  std::map<std::pair<std::uint32_t, int>, RadarTruthRow> by_frame_id;  // (frame, id)
};

// Columns frame,id,x_m,y_m,range_m,bearing_deg[,latitude_deg,longitude_deg,speed_mps,course_deg]. An absent
// file gives present = false (a real dataset); kParseError naming file:line for a bad row.
[[nodiscard]] Expected<RadarTruth> load_radar_truth(const std::string& path);

// Position error [m] (2-D, radar frame) and range error [m], per true-range bin.
// World-frame state errors (TrackOutput::world): position from latitude / longitude [m], speed [m/s], and
// course [deg] where the object moves at >= kCourseMinSpeedMps.
inline constexpr double kCourseMinSpeedMps = 1.0;
struct RadarErrors {
  std::array<std::vector<double>, kRadarErrorBins> position_m;
  std::array<std::vector<double>, kRadarErrorBins> range_m;
  std::array<std::vector<double>, kRadarErrorBins> world_position_m;
  std::array<std::vector<double>, kRadarErrorBins> speed_mps;
  std::array<std::vector<double>, kRadarErrorBins> course_deg;
  std::array<std::vector<double>, kRadarErrorBins> position_z;  // world error / stated position_std_m
  void append(const RadarErrors& other);
};

RadarErrors radar_errors(const std::vector<dataset::TrackRow>& tracks,
                         const std::vector<pipeline::TrackRadarRow>& radar,
                         const std::vector<dataset::GtRow>& gt, const RadarTruth& truth);

// Median of the values (0 when empty).
double median(std::vector<double> values);

}  // namespace usvt::bench
