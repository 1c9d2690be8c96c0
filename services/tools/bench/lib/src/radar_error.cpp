#include "usvt/bench/radar_error.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>

#include "usvt/geometry/angles.hpp"
#include "usvt/geometry/iou.hpp"

namespace usvt::bench {
namespace {

int bin_of(double range_m) {
  return std::clamp(static_cast<int>(range_m / 50.0), 0, kRadarErrorBins - 1);
}

// gt id of each track row (-1: none), per frame by IoU >= 0.5, the best pairs first.
std::vector<int> pair_with_gt(const std::vector<dataset::TrackRow>& tracks,
                              const std::vector<dataset::GtRow>& gt) {
  std::map<std::uint32_t, std::vector<std::size_t>> gt_by_frame;
  for (std::size_t g = 0; g < gt.size(); ++g)
    gt_by_frame[gt[g].frame].push_back(g);
  std::map<std::uint32_t, std::vector<std::size_t>> tracks_by_frame;
  for (std::size_t t = 0; t < tracks.size(); ++t)
    tracks_by_frame[tracks[t].frame].push_back(t);
  std::vector<int> out(tracks.size(), -1);
  for (const auto& [frame, ts] : tracks_by_frame) {
    const auto it = gt_by_frame.find(frame);
    if (it == gt_by_frame.end()) continue;
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t t : ts)
      for (std::size_t g : it->second) {
        const double v = geometry::iou_plain(geometry::to_tlbr(tracks[t].box), geometry::to_tlbr(gt[g].box));
        if (v >= 0.5) pairs.emplace_back(-v, t, g);
      }
    std::sort(pairs.begin(), pairs.end());
    std::map<std::size_t, bool> gt_used;
    for (const auto& [neg, t, g] : pairs) {
      (void)neg;
      if (out[t] >= 0 || gt_used[g]) continue;
      out[t] = gt[g].id;
      gt_used[g] = true;
    }
  }
  return out;
}

// Local metres between two nearby latitude / longitude positions (equirectangular; exact enough at a few km).
double ground_distance_m(double lat_a, double lon_a, double lat_b, double lon_b) {
  constexpr double kEarthRadiusM = 6371008.8;
  using geometry::kDegToRad;
  const double north = (lat_a - lat_b) * kDegToRad * kEarthRadiusM;
  const double east =
      (lon_a - lon_b) * kDegToRad * kEarthRadiusM * std::cos(0.5 * (lat_a + lat_b) * kDegToRad);
  return std::hypot(north, east);
}

void add_world_errors(const TrackWorld& w, const RadarTruthRow& truth, std::size_t bin, RadarErrors& errors) {
  const double d =
      ground_distance_m(w.latitude_deg, w.longitude_deg, truth.latitude_deg, truth.longitude_deg);
  errors.world_position_m[bin].push_back(d);
  if (w.position_std_m > 0.0) errors.position_z[bin].push_back(d / w.position_std_m);
  errors.speed_mps[bin].push_back(std::abs(w.speed_mps - truth.speed_mps));
  if (truth.speed_mps >= kCourseMinSpeedMps) {
    const double diff = std::fmod(std::abs(w.course_deg - truth.course_deg), 360.0);
    errors.course_deg[bin].push_back(std::min(diff, 360.0 - diff));
  }
}

}  // namespace

Expected<RadarTruth> load_radar_truth(const std::string& path) {
  RadarTruth truth;
  std::ifstream in(path);
  if (!in) return truth;
  truth.present = true;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 || line.empty()) continue;  // header
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::uint32_t frame = 0;
    int id = 0;
    double bearing = 0;
    RadarTruthRow row;
    if (!(fields >> frame >> id >> row.x_m >> row.y_m >> row.range_m >> bearing))
      return Status(StatusCode::kParseError, path + ":" + std::to_string(line_no) + ": expected 6 numbers");
    if (fields >> row.latitude_deg) {
      if (!(fields >> row.longitude_deg >> row.speed_mps >> row.course_deg))
        return Status(StatusCode::kParseError,
                      path + ":" + std::to_string(line_no) + ": expected 10 numbers with latitude_deg");
      row.world = true;
    }
    truth.by_frame_id[{frame, id}] = row;
  }
  return truth;
}

void RadarErrors::append(const RadarErrors& other) {
  const auto join = [](auto& into, const auto& from) {
    for (std::size_t k = 0; k < into.size(); ++k)
      into[k].insert(into[k].end(), from[k].begin(), from[k].end());
  };
  join(position_m, other.position_m);
  join(range_m, other.range_m);
  join(world_position_m, other.world_position_m);
  join(speed_mps, other.speed_mps);
  join(course_deg, other.course_deg);
  join(position_z, other.position_z);
}

RadarErrors radar_errors(const std::vector<dataset::TrackRow>& tracks,
                         const std::vector<pipeline::TrackRadarRow>& radar,
                         const std::vector<dataset::GtRow>& gt, const RadarTruth& truth) {
  RadarErrors errors;
  if (!truth.present || radar.empty()) return errors;
  std::map<std::pair<std::uint32_t, std::uint64_t>, const pipeline::TrackRadarRow*> radar_of;
  for (const auto& r : radar)
    radar_of[{r.frame, r.id}] = &r;
  const std::vector<int> gt_id = pair_with_gt(tracks, gt);
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (gt_id[t] < 0) continue;
    const auto r = radar_of.find({tracks[t].frame, static_cast<std::uint64_t>(tracks[t].id)});
    const auto g = truth.by_frame_id.find({tracks[t].frame, gt_id[t]});
    if (r == radar_of.end() || g == truth.by_frame_id.end()) continue;
    const RadarTruthRow& truth_row = g->second;
    const pipeline::TrackRadarRow& row = *r->second;
    const auto b = static_cast<std::size_t>(bin_of(truth_row.range_m));
    if (row.position_valid) {
      errors.position_m[b].push_back(std::hypot(row.x_m - truth_row.x_m, row.y_m - truth_row.y_m));
      errors.range_m[b].push_back(std::abs(row.range_m - truth_row.range_m));
    }
    if (truth_row.world && row.world.valid && row.world.geodetic_valid)
      add_world_errors(row.world, truth_row, b, errors);
  }
  return errors;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace usvt::bench
