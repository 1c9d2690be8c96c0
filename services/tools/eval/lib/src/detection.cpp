#include "usvt/eval/detection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>

namespace usvt::eval {
namespace {

constexpr int kMaxDetsPerImage = 100;
constexpr int kNumRecallPoints = 101;

// np.linspace(start, stop, num): i * step + start, the last value exactly stop.
template <std::size_t N>
std::array<double, N> linspace(double start, double stop) {
  std::array<double, N> out{};
  const double step = (stop - start) / static_cast<double>(N - 1);
  for (std::size_t i = 0; i < N; ++i)
    out[i] = static_cast<double>(i) * step + start;
  out[N - 1] = stop;
  return out;
}

// pycocotools' bbIou for boxes (x, y, w, h), not crowd.
double coco_iou(const BoxTlwh& d, const BoxTlwh& g) {
  const double w = std::fmin(d.width + d.left, g.width + g.left) - std::fmax(d.left, g.left);
  if (w <= 0) return 0.0;
  const double h = std::fmin(d.height + d.top, g.height + g.top) - std::fmax(d.top, g.top);
  if (h <= 0) return 0.0;
  const double i = w * h;
  return i / (d.width * d.height + g.width * g.height - i);
}

struct ScoredDet {
  double score;
  bool matched[kNumIouThresholds];
  bool ignored[kNumIouThresholds];
};

}  // namespace

std::array<double, kNumIouThresholds> coco_average_precision(const std::vector<DetectionImage>& images) {
  const auto thresholds = linspace<kNumIouThresholds>(0.5, 0.95);
  const auto recall_points = linspace<kNumRecallPoints>(0.0, 1.0);
  std::array<double, kNumIouThresholds> ap{};
  std::vector<ScoredDet> all;
  int num_gt = 0;
  std::vector<std::size_t> gt_order;
  std::vector<std::size_t> det_order;
  std::vector<char> gt_matched;
  for (const DetectionImage& image : images) {
    // Non-ignored gt first (stable), as COCOeval sorts by the ignore flag.
    gt_order.resize(image.gt.size());
    std::iota(gt_order.begin(), gt_order.end(), 0);
    std::stable_sort(gt_order.begin(), gt_order.end(),
                     [&](std::size_t a, std::size_t b) { return image.gt_ignore[a] < image.gt_ignore[b]; });
    for (std::size_t g = 0; g < image.gt.size(); ++g)
      num_gt += image.gt_ignore[g] == 0 ? 1 : 0;
    det_order.resize(image.dets.size());
    std::iota(det_order.begin(), det_order.end(), 0);
    std::stable_sort(det_order.begin(), det_order.end(),
                     [&](std::size_t a, std::size_t b) { return image.scores[a] > image.scores[b]; });
    if (det_order.size() > static_cast<std::size_t>(kMaxDetsPerImage)) det_order.resize(kMaxDetsPerImage);
    const std::size_t first = all.size();
    for (std::size_t d : det_order) {
      ScoredDet sd{};
      sd.score = image.scores[d];
      all.push_back(sd);
    }
    for (int t = 0; t < kNumIouThresholds; ++t) {
      gt_matched.assign(image.gt.size(), 0);
      for (std::size_t k = 0; k < det_order.size(); ++k) {
        const BoxTlwh& det = image.dets[det_order[k]];
        double best = std::min(thresholds[static_cast<std::size_t>(t)], 1.0 - 1e-10);
        int m = -1;
        for (std::size_t gi = 0; gi < gt_order.size(); ++gi) {
          const std::size_t g = gt_order[gi];
          if (gt_matched[gi] != 0) continue;
          if (m > -1 && image.gt_ignore[gt_order[static_cast<std::size_t>(m)]] == 0 &&
              image.gt_ignore[g] == 1)
            break;
          const double iou = coco_iou(det, image.gt[g]);
          if (iou < best) continue;
          best = iou;
          m = static_cast<int>(gi);
        }
        if (m == -1) continue;
        gt_matched[static_cast<std::size_t>(m)] = 1;
        all[first + k].matched[t] = true;
        all[first + k].ignored[t] = image.gt_ignore[gt_order[static_cast<std::size_t>(m)]] != 0;
      }
    }
  }
  if (num_gt == 0) {
    ap.fill(-1.0);
    return ap;
  }
  // Concatenated over images, sorted by score with a stable sort (np.argsort(-scores, kind='mergesort')).
  std::vector<std::size_t> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return all[a].score > all[b].score; });
  const double spacing = std::numeric_limits<double>::epsilon();  // np.spacing(1)
  std::vector<double> recall;
  std::vector<double> precision;
  for (int t = 0; t < kNumIouThresholds; ++t) {
    recall.clear();
    precision.clear();
    double tp = 0;
    double fp = 0;
    for (std::size_t k : order) {
      const ScoredDet& d = all[k];
      if (d.ignored[t]) {
        // dtIg: neither TP nor FP, but still a point of the cumulative curves.
      } else if (d.matched[t]) {
        tp += 1;
      } else {
        fp += 1;
      }
      recall.push_back(tp / num_gt);
      precision.push_back(tp / (fp + tp + spacing));
    }
    for (std::size_t i = precision.size(); i-- > 1;) {
      if (precision[i] > precision[i - 1]) precision[i - 1] = precision[i];
    }
    double sum = 0.0;
    for (std::size_t r = 0; r < recall_points.size(); ++r) {
      const auto pos = static_cast<std::size_t>(
          std::lower_bound(recall.begin(), recall.end(), recall_points[r]) - recall.begin());
      if (pos < precision.size()) sum += precision[pos];
    }
    ap[static_cast<std::size_t>(t)] = sum / kNumRecallPoints;
  }
  return ap;
}

Expected<DetectionResult> evaluate_detections(const std::vector<SequenceInput>& sequences,
                                              const ClassScheme& scheme) {
  DetectionResult result;
  double sum50 = 0;
  double sum50_95 = 0;
  int with_gt = 0;
  for (const EvalClass& cls : scheme.classes) {
    const bool any_class = scheme.mode == ClassMode::kClassAgnostic;
    auto gt_in_class = [&](int c) {
      return any_class ? std::find(scheme.valid_file_ids.begin(), scheme.valid_file_ids.end(), c) !=
                             scheme.valid_file_ids.end()
                       : c == cls.file_id;
    };
    std::vector<DetectionImage> images;
    ClassAp out;
    out.name = cls.name;
    for (const SequenceInput& s : sequences) {
      for (std::size_t t = 0; t < s.gt.frames.size(); ++t) {
        const MotFrame& gt = s.gt.frames[t];
        const MotFrame& det = s.tracker.frames[t];
        DetectionImage image;
        for (std::size_t i = 0; i < gt.ids.size(); ++i) {
          if (!gt_in_class(gt.classes[i])) continue;
          image.gt.push_back(gt.boxes[i]);
          image.gt_ignore.push_back(gt.zero_marked[i] == 0 ? 1 : 0);
          out.num_gt += gt.zero_marked[i] != 0 ? 1 : 0;
        }
        for (std::size_t j = 0; j < det.ids.size(); ++j) {
          if (scheme.mode == ClassMode::kPerClass) {
            if (!s.tracker.has_class_column) {
              return error(
                  StatusCode::kInvalidArgument,
                  s.tracker.source + ":" + std::to_string(det.lines[j]) +
                      ": per-class detection mAP needs a class column (field 8); or use --class-agnostic");
            }
            if (det.classes[j] != cls.file_id) continue;
          }
          image.dets.push_back(det.boxes[j]);
          image.scores.push_back(det.confidences[j]);
          ++out.num_dets;
        }
        if (!image.gt.empty() || !image.dets.empty()) images.push_back(std::move(image));
      }
    }
    out.ap = coco_average_precision(images);
    if (out.ap[0] >= 0) {
      out.ap50 = out.ap[0];
      double sum = 0;
      for (double v : out.ap)
        sum += v;
      out.ap50_95 = sum / kNumIouThresholds;
      sum50 += out.ap50;
      sum50_95 += out.ap50_95;
      ++with_gt;
    }
    result.classes.push_back(out);
  }
  if (with_gt > 0) {
    result.map50 = sum50 / with_gt;
    result.map50_95 = sum50_95 / with_gt;
  }
  return result;
}

namespace {
std::string value_text(double v) {
  if (v < 0) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", 100.0 * v);
  return buffer;
}
std::string exact(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}
}  // namespace

std::string format_detection_table(const DetectionResult& result) {
  std::ostringstream out;
  out << "usvt-eval det: COCO-style AP (%), 101-point interpolation, max 100 detections per frame\n";
  char line[160];
  std::snprintf(line, sizeof line, "%-10s %8s %8s %10s %8s\n", "class", "gt", "dets", "AP50", "AP50-95");
  out << line;
  for (const ClassAp& c : result.classes) {
    std::snprintf(line, sizeof line, "%-10s %8d %8d %10s %8s\n", c.name.c_str(), c.num_gt, c.num_dets,
                  value_text(c.ap50).c_str(), value_text(c.ap50_95).c_str());
    out << line;
  }
  std::snprintf(line, sizeof line, "%-10s %8s %8s %10s %8s\n", "mAP", "", "",
                value_text(result.map50).c_str(), value_text(result.map50_95).c_str());
  out << line;
  return out.str();
}

std::string format_detection_json(const DetectionResult& result) {
  std::ostringstream out;
  out << "{\n  \"tool\": \"usvt-eval det\",\n  \"mAP50\": " << exact(result.map50)
      << ",\n  \"mAP50_95\": " << exact(result.map50_95) << ",\n  \"classes\": {";
  for (std::size_t c = 0; c < result.classes.size(); ++c) {
    const ClassAp& a = result.classes[c];
    out << (c ? "," : "") << "\n    \"" << a.name << "\": {\"gt\": " << a.num_gt
        << ", \"dets\": " << a.num_dets << ", \"AP50\": " << exact(a.ap50)
        << ", \"AP50_95\": " << exact(a.ap50_95) << ", \"AP\": [";
    for (std::size_t t = 0; t < a.ap.size(); ++t)
      out << (t ? "," : "") << exact(a.ap[t]);
    out << "]}";
  }
  out << "\n  }\n}\n";
  return out.str();
}

std::string format_detection_csv(const DetectionResult& result) {
  std::ostringstream out;
  out << "class,gt,dets,AP50,AP50_95\n";
  for (const ClassAp& a : result.classes) {
    out << a.name << ',' << a.num_gt << ',' << a.num_dets << ',' << exact(a.ap50) << ',' << exact(a.ap50_95)
        << '\n';
  }
  out << "mAP,,," << exact(result.map50) << ',' << exact(result.map50_95) << '\n';
  return out.str();
}

}  // namespace usvt::eval
