#include "usvt/detect/nanodet_decode.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace usvt::detect {

CenterWarp make_center_warp(int image_width, int image_height, int input_width, int input_height) {
  CenterWarp w;
  if (image_width <= 0 || image_height <= 0) return w;
  w.scale = std::min(static_cast<double>(input_width) / image_width,
                     static_cast<double>(input_height) / image_height);
  w.offset_x = 0.5 * input_width - w.scale * 0.5 * image_width;
  w.offset_y = 0.5 * input_height - w.scale * 0.5 * image_height;
  return w;
}

BoxTlwh unwarp(const BoxTlwh& input_box, const CenterWarp& warp, int image_width, int image_height) {
  auto to_image = [&](double v, double offset, int limit) {
    return std::clamp((v - offset) / warp.scale, 0.0, static_cast<double>(limit));
  };
  const double x1 = to_image(input_box.left, warp.offset_x, image_width);
  const double y1 = to_image(input_box.top, warp.offset_y, image_height);
  const double x2 = to_image(input_box.right(), warp.offset_x, image_width);
  const double y2 = to_image(input_box.bottom(), warp.offset_y, image_height);
  return BoxTlwh{x1, y1, x2 - x1, y2 - y1};
}

double distribution_expectation(const float* logits, int bins) {
  const float top = *std::max_element(logits, logits + bins);
  double sum = 0.0;
  double weighted = 0.0;
  for (int k = 0; k < bins; ++k) {
    const double e = std::exp(static_cast<double>(logits[k] - top));
    sum += e;
    weighted += k * e;
  }
  return weighted / sum;
}

namespace {

// The box of one cell: four expectations times the stride from the cell centre, clipped to the input.
bool cell_box(const NanodetLevel& level, int cell, const NanodetParams& params, BoxTlwh& box) {
  const int bins = params.reg_max + 1;
  const float* d = level.distances + static_cast<std::size_t>(cell) * 4 * static_cast<std::size_t>(bins);
  double side[4];
  for (int s = 0; s < 4; ++s) {
    side[s] = distribution_expectation(d + s * bins, bins) * level.stride;
    if (!std::isfinite(side[s])) return false;
  }
  const double cx = (cell % level.grid_width + 0.5) * level.stride;
  const double cy = (cell / level.grid_width + 0.5) * level.stride;
  const double x1 = std::clamp(cx - side[0], 0.0, static_cast<double>(params.input_width));
  const double y1 = std::clamp(cy - side[1], 0.0, static_cast<double>(params.input_height));
  const double x2 = std::clamp(cx + side[2], 0.0, static_cast<double>(params.input_width));
  const double y2 = std::clamp(cy + side[3], 0.0, static_cast<double>(params.input_height));
  if (!(x2 > x1) || !(y2 > y1)) return false;
  box = BoxTlwh{x1, y1, x2 - x1, y2 - y1};
  return true;
}

int mapped_class(int model_class, const NanodetParams& params) {
  if (params.raw_classes) return model_class;
  if (model_class >= static_cast<int>(params.class_map.size())) return -1;
  return params.class_map[static_cast<std::size_t>(model_class)];
}

void decode_level(const NanodetLevel& level, const NanodetParams& params, std::vector<Detection>& out) {
  const int cells = level.grid_width * level.grid_height;
  for (int i = 0; i < cells; ++i) {
    const float* s =
        level.scores + static_cast<std::size_t>(i) * static_cast<std::size_t>(params.num_classes);
    BoxTlwh box;
    bool have_box = false;
    for (int c = 0; c < params.num_classes; ++c) {
      const double score = s[c];
      if (!(score >= params.score_threshold) || !std::isfinite(score)) continue;  // also skips NaN
      const int mapped = mapped_class(c, params);
      if (mapped < 0) continue;
      if (!have_box && !cell_box(level, i, params, box)) break;
      have_box = true;
      out.push_back(Detection{box, mapped, std::min(score, 1.0)});
    }
  }
}

}  // namespace

std::vector<Detection> decode_nanodet(const std::vector<NanodetLevel>& levels, const NanodetParams& params) {
  std::vector<Detection> out;
  if (params.num_classes <= 0 || params.reg_max < 0) return out;
  for (const auto& level : levels) {
    if (level.scores == nullptr || level.distances == nullptr || level.grid_width <= 0 ||
        level.grid_height <= 0 || level.stride <= 0) {
      continue;
    }
    decode_level(level, params, out);
  }
  if (static_cast<int>(out.size()) > params.max_candidates) {
    std::partial_sort(out.begin(), out.begin() + params.max_candidates, out.end(),
                      [](const Detection& x, const Detection& y) { return x.score > y.score; });
    out.resize(static_cast<std::size_t>(params.max_candidates));
  }
  return out;
}

namespace {

// [1, N, K] or [N, K] -> (N, K); anything else -> (-1, -1).
std::pair<int, int> rows_cols(const std::vector<int>& shape) {
  std::vector<int> dims(shape.begin(), shape.end());
  while (dims.size() > 2 && dims.front() == 1)
    dims.erase(dims.begin());
  if (dims.size() != 2) return {-1, -1};
  return {dims[0], dims[1]};
}

std::string dims_text(const std::vector<int>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i)
    out += (i ? ", " : "") + std::to_string(shape[i]);
  return out + "]";
}

}  // namespace

Expected<NanodetShape> check_nanodet_shapes(const std::vector<std::vector<int>>& shapes,
                                            const std::vector<std::string>& names,
                                            const std::vector<int>& strides, int reg_max, int input_width,
                                            int input_height) {
  if (shapes.size() != 2 * strides.size() || names.size() != shapes.size()) {
    return Status(StatusCode::kParseError, "nanodet layout needs " + std::to_string(2 * strides.size()) +
                                               " outputs (scores and distributions per stride), got " +
                                               std::to_string(shapes.size()));
  }
  NanodetShape out;
  for (std::size_t i = 0; i < strides.size(); ++i) {
    const int s = strides[i];
    const int gw = (input_width + s - 1) / s;
    const int gh = (input_height + s - 1) / s;
    const auto cls = rows_cols(shapes[2 * i]);
    const auto dis = rows_cols(shapes[2 * i + 1]);
    const int cells = gw * gh;
    if (cls.first != cells || cls.second < 1 || (out.num_classes != 0 && cls.second != out.num_classes)) {
      return Status(StatusCode::kParseError,
                    "nanodet output '" + names[2 * i] + "' is " + dims_text(shapes[2 * i]) +
                        ", expected [1, " + std::to_string(cells) + ", C] for stride " + std::to_string(s));
    }
    if (dis.first != cells || dis.second != 4 * (reg_max + 1)) {
      return Status(StatusCode::kParseError,
                    "nanodet output '" + names[2 * i + 1] + "' is " + dims_text(shapes[2 * i + 1]) +
                        ", expected [1, " + std::to_string(cells) + ", " + std::to_string(4 * (reg_max + 1)) +
                        "] for stride " + std::to_string(s) + " and reg_max " + std::to_string(reg_max));
    }
    out.num_classes = cls.second;
    out.grid_width.push_back(gw);
    out.grid_height.push_back(gh);
  }
  return out;
}

const std::vector<std::string>& coco_class_names() {
  static const std::vector<std::string> names{"person",        "bicycle",      "car",
                                              "motorcycle",    "airplane",     "bus",
                                              "train",         "truck",        "boat",
                                              "traffic light", "fire hydrant", "stop sign",
                                              "parking meter", "bench",        "bird",
                                              "cat",           "dog",          "horse",
                                              "sheep",         "cow",          "elephant",
                                              "bear",          "zebra",        "giraffe",
                                              "backpack",      "umbrella",     "handbag",
                                              "tie",           "suitcase",     "frisbee",
                                              "skis",          "snowboard",    "sports ball",
                                              "kite",          "baseball bat", "baseball glove",
                                              "skateboard",    "surfboard",    "tennis racket",
                                              "bottle",        "wine glass",   "cup",
                                              "fork",          "knife",        "spoon",
                                              "bowl",          "banana",       "apple",
                                              "sandwich",      "orange",       "broccoli",
                                              "carrot",        "hot dog",      "pizza",
                                              "donut",         "cake",         "chair",
                                              "couch",         "potted plant", "bed",
                                              "dining table",  "toilet",       "tv",
                                              "laptop",        "mouse",        "remote",
                                              "keyboard",      "cell phone",   "microwave",
                                              "oven",          "toaster",      "sink",
                                              "refrigerator",  "book",         "clock",
                                              "vase",          "scissors",     "teddy bear",
                                              "hair drier",    "toothbrush"};
  return names;
}

}  // namespace usvt::detect
