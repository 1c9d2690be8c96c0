#pragma once
// NanoDet (GFL head) output decoding, its centred warp letterbox and the COCO class table, on plain buffers
// (no OpenCV), shared by every inference backend and testable without a network.
//
// Per stride s the model gives a class-score tensor [1, N, C] (sigmoid already applied) and a box
// distribution tensor [1, N, 4 * (reg_max + 1)]; cell i is at column i % grid_w, row i / grid_w, with
// grid_w = ceil(input_width / s). Each side (left, top, right, bottom) of cell i is the softmax expectation
// of its reg_max + 1 logits (sum of k * p_k) times s, measured from the cell centre ((x + 0.5) s, (y + 0.5)
// s).

#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::detect {

// NanoDet's keep-ratio warp: input = scale * (image - image_size / 2) + input_size / 2, the same scale for x
// and y (the smaller of the two ratios), so the image sits centred with the border split evenly (and
// fractionally) on both sides.
struct CenterWarp {
  double scale = 1.0;
  double offset_x = 0.0;  // [input px] input_x = scale * image_x + offset_x
  double offset_y = 0.0;  // [input px]
};
CenterWarp make_center_warp(int image_width, int image_height, int input_width, int input_height);
// A box in network-input pixels back to image pixels, clipped to the image.
BoxTlwh unwarp(const BoxTlwh& input_box, const CenterWarp& warp, int image_width, int image_height);

// sum_k k * softmax(logits)_k over `bins` values (numerically stable: the largest logit is subtracted).
double distribution_expectation(const float* logits, int bins);

// One stride's outputs. `scores` holds grid_w * grid_h rows of num_classes values, `distances` as many rows
// of 4 * (reg_max + 1).
struct NanodetLevel {
  int stride = 8;
  int grid_width = 0;
  int grid_height = 0;
  const float* scores = nullptr;
  const float* distances = nullptr;
};

struct NanodetParams {
  int num_classes = 80;
  int reg_max = 10;  // bins per side = reg_max + 1
  int input_width = 416;
  int input_height = 416;
  double score_threshold = 0.1;
  // Model class -> usvt class (ObjectClass value); -1 or past the end: dropped. Empty with raw_classes.
  std::vector<int> class_map;
  bool raw_classes = false;  // class_id is the model's own class index (class_map ignored)
  int max_candidates = 30000;
};

// Candidates in network-input pixels (boxes clipped to the input), one per (cell, class) whose score is at
// or above the threshold and whose class is kept; highest scores kept when over max_candidates. Not yet
// suppressed (NMS is the caller's).
std::vector<Detection> decode_nanodet(const std::vector<NanodetLevel>& levels, const NanodetParams& params);

// Checks the output shapes of a NanoDet model, score then distribution tensor per stride in the order of
// `strides`: each [1, N, C] and [1, N, 4 (reg_max + 1)] (leading 1s optional) with N = ceil(input_height /
// s) * ceil(input_width / s) and one C for every stride. Gives the class count, or kParseError naming the
// tensor and the shape expected.
struct NanodetShape {
  int num_classes = 0;
  std::vector<int> grid_width;
  std::vector<int> grid_height;
};
Expected<NanodetShape> check_nanodet_shapes(const std::vector<std::vector<int>>& shapes,
                                            const std::vector<std::string>& names,
                                            const std::vector<int>& strides, int reg_max, int input_width,
                                            int input_height);

// The 80 class names of COCO in the order detectors trained on it number them (0 person ... 79 toothbrush).
const std::vector<std::string>& coco_class_names();

}  // namespace usvt::detect
