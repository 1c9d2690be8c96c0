#pragma once
// Helpers of the track tests: det.txt / reference rows, frame building.

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "usvt/track/tracker.hpp"

namespace usvt::track::test {

struct Row {
  std::uint32_t frame = 0;
  std::uint64_t id = 0;
  double x = 0, y = 0, w = 0, h = 0, score = 0;
};

inline std::vector<Row> read_rows(const std::string& path) {
  std::vector<Row> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double f = 0, id = 0;
    Row r;
    ss >> f >> id >> r.x >> r.y >> r.w >> r.h >> r.score;
    r.frame = static_cast<std::uint32_t>(f);
    r.id = static_cast<std::uint64_t>(id < 0 ? 0 : id);
    rows.push_back(r);
  }
  return rows;
}

inline Detection det(double x, double y, double w, double h, double score, int cls = 0) {
  Detection d;
  d.box = {x, y, w, h};
  d.score = score;
  d.class_id = cls;
  return d;
}

inline FrameInput frame(std::uint32_t index, std::vector<Detection> dets) {
  FrameInput in;
  in.frame = index;
  in.detections = std::move(dets);
  return in;
}

inline std::unique_ptr<Tracker> make(const TrackerConfig& config) {
  auto t = make_tracker(config);
  if (!t) throw std::runtime_error(t.status().to_string());
  return std::move(*t);
}

inline TrackerConfig reference(TrackerKind kind) {
  return make_preset(kind, Preset::kReference);
}

}  // namespace usvt::track::test
