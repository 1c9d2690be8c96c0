#include "usvt/bench/radar_error.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>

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
    double x = 0, y = 0, range = 0, bearing = 0;
    if (!(fields >> frame >> id >> x >> y >> range >> bearing))
      return Status(StatusCode::kParseError, path + ":" + std::to_string(line_no) + ": expected 6 numbers");
    truth.by_frame_id[{frame, id}] = {x, y, range};
  }
  return truth;
}

void RadarErrors::append(const RadarErrors& other) {
  for (int b = 0; b < kRadarErrorBins; ++b) {
    const auto k = static_cast<std::size_t>(b);
    position_m[k].insert(position_m[k].end(), other.position_m[k].begin(), other.position_m[k].end());
    range_m[k].insert(range_m[k].end(), other.range_m[k].begin(), other.range_m[k].end());
  }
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
    const auto& [x, y, range] = g->second;
    const auto b = static_cast<std::size_t>(bin_of(range));
    errors.position_m[b].push_back(std::hypot(r->second->x_m - x, r->second->y_m - y));
    errors.range_m[b].push_back(std::abs(r->second->range_m - range));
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
