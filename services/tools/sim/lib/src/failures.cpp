#include "usvt/sim/failures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/geometry/iou.hpp"

namespace usvt::sim {
namespace {

double iou(const BoxTlwh& a, const BoxTlwh& b) {
  return geometry::iou_plain(geometry::to_tlbr(a), geometry::to_tlbr(b));
}

int range_bin(double range_m) {
  return std::clamp(static_cast<int>(range_m / 50.0), 0, kFailureRangeBins - 1);
}

// Camera side: detections against the gt of each frame, and the gt's own frame-to-frame jumps.
void count_camera(const std::vector<dataset::GtRow>& gt, const std::vector<dataset::DetRow>& det,
                  double low_score, SequenceFailures& out) {
  std::map<std::uint32_t, std::vector<const dataset::DetRow*>> det_by_frame;
  for (const auto& d : det)
    det_by_frame[d.frame].push_back(&d);
  std::map<std::pair<int, std::uint32_t>, BoxTlwh> by_id_frame;
  for (const auto& g : gt) {
    if (!g.active || !(g.visibility > 0.0)) continue;
    ++out.gt_boxes;
    by_id_frame[{g.id, g.frame}] = g.box;
    double best_score = -1.0;
    const auto it = det_by_frame.find(g.frame);
    if (it != det_by_frame.end()) {
      for (const dataset::DetRow* d : it->second)
        if (iou(g.box, d->box) >= 0.5) best_score = std::max(best_score, d->confidence);
    }
    if (best_score < 0.0) {
      ++out.undetected;
    } else if (best_score < low_score) {
      ++out.low_only;
    }
  }
  for (const auto& [key, box] : by_id_frame) {
    const auto next = by_id_frame.find({key.first, key.second + 1});
    if (next == by_id_frame.end()) continue;
    const double v = iou(box, next->second);
    ++out.consecutive;
    out.consecutive_iou_sum += v;
    if (v < 0.5) ++out.consecutive_below_half;
  }
}

Status count_radar(const dataset::SequencePaths& seq, dataset::ParseReport* report, SequenceFailures& out) {
  for (std::uint32_t frame : dataset::radar_frames(seq)) {
    auto scan = dataset::read_radar_csv(seq.radar(frame), {}, report);
    if (!scan) return scan.status();
    struct Object {
      int label = -1;
      std::uint64_t points = 0;
      double range_sum = 0.0;
    };
    std::map<int, Object> objects;
    for (const RadarPoint& p : scan->points) {
      if (p.label < 0 || p.label > 2 || p.instance < 0) continue;
      Object& o = objects[p.instance];
      o.label = p.label;
      ++o.points;
      o.range_sum += p.range_m;
    }
    for (const auto& entry : objects) {
      const Object& o = entry.second;
      const auto c = static_cast<std::size_t>(o.label);
      const auto b = static_cast<std::size_t>(range_bin(o.range_sum / static_cast<double>(o.points)));
      ++out.radar_objects[c][b];
      out.radar_points[c][b] += o.points;
    }
  }
  return Status::ok();
}

std::string percent(std::uint64_t part, std::uint64_t whole) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", whole ? 100.0 * static_cast<double>(part) / whole : 0.0);
  return text;
}

}  // namespace

Expected<std::vector<SequenceFailures>> compute_failures(const std::string& root, const std::string& split,
                                                         double low_score, dataset::ParseReport* report) {
  auto ds = dataset::Dataset::open(root);
  if (!ds) return ds.status();
  std::vector<SequenceFailures> out;
  for (const dataset::SequencePaths& seq : ds->sequences()) {
    if (!split.empty() && split != dataset::to_string(seq.split)) continue;
    SequenceFailures f;
    f.name = seq.name;
    f.split = dataset::to_string(seq.split);
    auto gt = dataset::read_gt(seq.gt, dataset::ClassNumbering::kAuto, report);
    if (!gt) return gt.status();
    auto det = dataset::read_det(seq.det, report);
    if (!det) return det.status();
    count_camera(gt->rows, det->rows, low_score, f);
    if (auto s = count_radar(seq, report, f); !s.is_ok()) return s;
    out.push_back(std::move(f));
  }
  return out;
}

std::string format_failures_markdown(const std::vector<SequenceFailures>& sequences) {
  std::string out =
      "| sequence | split | gt boxes | no detection % | low-score only % | consecutive IoU (mean) | "
      "consecutive IoU < 0.5 % |\n|---|---|---:|---:|---:|---:|---:|\n";
  SequenceFailures all;
  char line[512];
  for (const auto& s : sequences) {
    std::snprintf(line, sizeof line, "| %s | %s | %llu | %s | %s | %.3f | %s |\n", s.name.c_str(),
                  s.split.c_str(), static_cast<unsigned long long>(s.gt_boxes),
                  percent(s.undetected, s.gt_boxes).c_str(), percent(s.low_only, s.gt_boxes).c_str(),
                  s.consecutive ? s.consecutive_iou_sum / static_cast<double>(s.consecutive) : 0.0,
                  percent(s.consecutive_below_half, s.consecutive).c_str());
    out += line;
    all.gt_boxes += s.gt_boxes;
    all.undetected += s.undetected;
    all.low_only += s.low_only;
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t b = 0; b < kFailureRangeBins; ++b) {
        all.radar_objects[c][b] += s.radar_objects[c][b];
        all.radar_points[c][b] += s.radar_points[c][b];
      }
  }
  std::snprintf(line, sizeof line, "| all | | %llu | %s | %s | | |\n\n",
                static_cast<unsigned long long>(all.gt_boxes), percent(all.undetected, all.gt_boxes).c_str(),
                percent(all.low_only, all.gt_boxes).c_str());
  out += line;
  out +=
      "Radar returns per object and scan (labelled points), by class and range:\n\n"
      "| class | 0-50 m | 50-100 m | 100-150 m | >= 150 m |\n|---|---:|---:|---:|---:|\n";
  const char* names[3] = {"ship", "boat", "vessel"};
  for (std::size_t c = 0; c < 3; ++c) {
    out += std::string("| ") + names[c];
    for (std::size_t b = 0; b < kFailureRangeBins; ++b) {
      const auto n = all.radar_objects[c][b];
      std::snprintf(line, sizeof line, " | %.1f (%llu)",
                    n ? static_cast<double>(all.radar_points[c][b]) / static_cast<double>(n) : 0.0,
                    static_cast<unsigned long long>(n));
      out += line;
    }
    out += " |\n";
  }
  out += "\n(in brackets: how many object-scans the mean is over)\n";
  return out;
}

}  // namespace usvt::sim
