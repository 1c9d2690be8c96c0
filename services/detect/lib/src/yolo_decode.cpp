#include "usvt/detect/yolo_decode.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace usvt::detect {

Letterbox make_letterbox(int image_width, int image_height, int input_width, int input_height) {
  Letterbox lb;
  if (image_width <= 0 || image_height <= 0) return lb;
  lb.scale = std::min(static_cast<double>(input_width) / image_width,
                      static_cast<double>(input_height) / image_height);
  lb.resized_width = std::clamp(static_cast<int>(std::lround(image_width * lb.scale)), 1, input_width);
  lb.resized_height = std::clamp(static_cast<int>(std::lround(image_height * lb.scale)), 1, input_height);
  lb.pad_x = static_cast<double>((input_width - lb.resized_width) / 2);
  lb.pad_y = static_cast<double>((input_height - lb.resized_height) / 2);
  return lb;
}

BoxTlwh unletterbox(const BoxTlwh& input_box, const Letterbox& letterbox, int image_width, int image_height) {
  // Independent x/y factors: the rounded resized size, not `scale`, is what the image was stretched to.
  const double sx =
      letterbox.resized_width > 0 ? static_cast<double>(image_width) / letterbox.resized_width : 1.0;
  const double sy =
      letterbox.resized_height > 0 ? static_cast<double>(image_height) / letterbox.resized_height : 1.0;
  const double x1 =
      std::clamp((input_box.left - letterbox.pad_x) * sx, 0.0, static_cast<double>(image_width));
  const double y1 =
      std::clamp((input_box.top - letterbox.pad_y) * sy, 0.0, static_cast<double>(image_height));
  const double x2 =
      std::clamp((input_box.right() - letterbox.pad_x) * sx, 0.0, static_cast<double>(image_width));
  const double y2 =
      std::clamp((input_box.bottom() - letterbox.pad_y) * sy, 0.0, static_cast<double>(image_height));
  return BoxTlwh{x1, y1, x2 - x1, y2 - y1};
}

std::string shape_to_string(const std::vector<int>& shape) {
  std::ostringstream out;
  out << '[';
  for (std::size_t i = 0; i < shape.size(); ++i)
    out << (i ? ", " : "") << shape[i];
  out << ']';
  return out.str();
}

Expected<LayoutDecision> decide_layout(const std::vector<int>& shape, YoloLayout requested,
                                       int expected_classes) {
  std::vector<int> dims;
  bool leading = true;
  for (int d : shape) {
    if (leading && d == 1) continue;
    leading = false;
    dims.push_back(d);
  }
  // A batch of one with a single box squeezes to one dim too few: restore it.
  while (dims.size() < 2 && shape.size() >= 2)
    dims.insert(dims.begin(), 1);
  if (dims.size() != 2) {
    return Status(StatusCode::kParseError, "output shape " + shape_to_string(shape) +
                                               " is not a YOLO layout ([1, N, 5 + C] or [1, 4 + C, N])");
  }
  const int a = dims[0];
  const int b = dims[1];
  const bool v8_possible = a - 4 >= 1;
  const bool v5_possible = b - 5 >= 1;
  LayoutDecision v8{YoloLayout::kV8, b, a - 4};
  LayoutDecision v5{YoloLayout::kV5, a, b - 5};
  if (requested == YoloLayout::kV8) {
    if (!v8_possible) {
      return Status(StatusCode::kInvalidArgument,
                    "layout v8 needs [1, 4 + C, N] with C >= 1, output shape is " + shape_to_string(shape));
    }
    return v8;
  }
  if (requested == YoloLayout::kV5) {
    if (!v5_possible) {
      return Status(StatusCode::kInvalidArgument,
                    "layout v5 needs [1, N, 5 + C] with C >= 1, output shape is " + shape_to_string(shape));
    }
    return v5;
  }
  if (!v8_possible && !v5_possible) {
    return Status(StatusCode::kParseError, "output shape " + shape_to_string(shape) +
                                               " is not a YOLO layout ([1, N, 5 + C] or [1, 4 + C, N])");
  }
  if (v8_possible && !v5_possible) return v8;
  if (v5_possible && !v8_possible) return v5;
  const bool v8_matches = v8.num_classes == expected_classes;
  const bool v5_matches = v5.num_classes == expected_classes;
  if (v8_matches != v5_matches) return v8_matches ? v8 : v5;
  return b > a ? v8 : v5;
}

std::vector<Detection> decode_yolo(const float* data, const LayoutDecision& layout,
                                   const DecodeParams& params) {
  std::vector<Detection> out;
  const int n = layout.num_boxes;
  const int c = layout.num_classes;
  const bool v8 = layout.layout == YoloLayout::kV8;
  // Element (attribute k of box i).
  auto at = [&](int i, int k) -> float {
    return v8 ? data[static_cast<std::size_t>(k) * n + i] : data[static_cast<std::size_t>(i) * (5 + c) + k];
  };
  const int first_class = v8 ? 4 : 5;
  for (int i = 0; i < n; ++i) {
    const double objectness = v8 ? 1.0 : static_cast<double>(at(i, 4));
    if (!(objectness >= params.score_threshold)) continue;  // also skips NaN; class scores are <= 1
    int best = -1;
    double best_score = -1.0;
    for (int k = 0; k < c; ++k) {
      const double s = at(i, first_class + k);
      if (s > best_score) {
        best_score = s;
        best = k;
      }
    }
    const double score = objectness * best_score;
    if (!(score >= params.score_threshold) || !std::isfinite(score)) continue;
    if (best < 0 || best >= static_cast<int>(params.class_map.size())) continue;
    const int mapped = params.class_map[static_cast<std::size_t>(best)];
    if (mapped < 0) continue;
    const double cx = at(i, 0), cy = at(i, 1), w = at(i, 2), h = at(i, 3);
    if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(w) || !std::isfinite(h) || w <= 0.0 ||
        h <= 0.0) {
      continue;
    }
    out.push_back(Detection{BoxTlwh{cx - 0.5 * w, cy - 0.5 * h, w, h}, mapped, std::min(score, 1.0)});
  }
  if (static_cast<int>(out.size()) > params.max_candidates) {
    std::partial_sort(out.begin(), out.begin() + params.max_candidates, out.end(),
                      [](const Detection& x, const Detection& y) { return x.score > y.score; });
    out.resize(static_cast<std::size_t>(params.max_candidates));
  }
  return out;
}

double box_iou(const BoxTlwh& a, const BoxTlwh& b) {
  const double iw = std::min(a.right(), b.right()) - std::max(a.left, b.left);
  const double ih = std::min(a.bottom(), b.bottom()) - std::max(a.top, b.top);
  if (iw <= 0.0 || ih <= 0.0) return 0.0;
  const double inter = iw * ih;
  const double uni = a.area() + b.area() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

std::vector<Detection> nms_class_aware(std::vector<Detection> boxes, double iou_threshold, int max_out) {
  std::stable_sort(boxes.begin(), boxes.end(),
                   [](const Detection& x, const Detection& y) { return x.score > y.score; });
  std::vector<Detection> kept;
  for (const auto& candidate : boxes) {
    if (static_cast<int>(kept.size()) >= max_out) break;
    bool suppressed = false;
    for (const auto& k : kept) {
      if (k.class_id == candidate.class_id && box_iou(k.box, candidate.box) > iou_threshold) {
        suppressed = true;
        break;
      }
    }
    if (!suppressed) kept.push_back(candidate);
  }
  return kept;
}

}  // namespace usvt::detect
