#pragma once
// Decoding of YOLO output tensors, letterbox geometry and class-aware NMS, on plain buffers (no OpenCV), so
// they are testable without a network and shared by every inference backend.

#include <cstdint>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/detect/config.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::detect {

// Image -> network input: resize by `scale` (same for x and y), then pad by (pad_x, pad_y) on the left/top.
struct Letterbox {
  double scale = 1.0;
  double pad_x = 0.0;  // [input px]
  double pad_y = 0.0;  // [input px]
  int resized_width = 0;
  int resized_height = 0;
};
// Centres the resized image in the input; the padding split puts the odd pixel right/bottom.
Letterbox make_letterbox(int image_width, int image_height, int input_width, int input_height);
// A box in network-input pixels back to image pixels, clipped to the image.
BoxTlwh unletterbox(const BoxTlwh& input_box, const Letterbox& letterbox, int image_width, int image_height);

// The layout of an output shape (leading 1s squeezed to [A, B]). kAuto decides: a layout is possible when its
// class count (A - 4 for kV8, B - 5 for kV5) is >= 1; when both are, the one whose class count equals
// `expected_classes` wins, else kV8 if B > A (anchors are the long axis), else kV5.
struct LayoutDecision {
  YoloLayout layout = YoloLayout::kV8;
  int num_boxes = 0;
  int num_classes = 0;
};
Expected<LayoutDecision> decide_layout(const std::vector<int>& shape, YoloLayout requested,
                                       int expected_classes);
std::string shape_to_string(const std::vector<int>& shape);

struct DecodeParams {
  double score_threshold = 0.1;
  std::vector<int> class_map;  // model class -> ObjectClass value; -1 or out of range: dropped
  int max_candidates = 30000;
};

// Candidates in network-input pixels, score = class score (kV8) or objectness x class score (kV5), best class
// per box only, class already mapped. Boxes with non-finite values or non-positive size are skipped.
std::vector<Detection> decode_yolo(const float* data, const LayoutDecision& layout,
                                   const DecodeParams& params);

// Class-aware greedy NMS: boxes sorted by score; a box is dropped when it overlaps a kept box of the same
// class by IoU > iou_threshold. Ties in score keep the earlier box. Returns at most max_out boxes.
std::vector<Detection> nms_class_aware(std::vector<Detection> boxes, double iou_threshold, int max_out);

double box_iou(const BoxTlwh& a, const BoxTlwh& b);

}  // namespace usvt::detect
