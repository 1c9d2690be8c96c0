#pragma once
// COCO-style detection AP, computed as pycocotools' COCOeval (bbox) computes it: per frame (= image) and
// class, detections sorted by score (stable) and cut to the 100 best; greedy matching per IoU threshold
// 0.50:0.05:0.95 against unmatched gt (ties: the later gt of equal IoU wins, as in COCOeval); precision made
// monotone and sampled at 101 recall points; AP = mean of the samples, mAP = mean over classes that have gt.
// Gt rows with active == 0 are "ignore" gt: detections matched to them count neither as TP nor FP.
// Detection files: frame,id,left,top,width,height,conf[,class]; in per-class mode the class column is
// required.

#include <array>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/eval/mot_input.hpp"
#include "usvt/eval/trackeval.hpp"

namespace usvt::eval {

constexpr int kNumIouThresholds = 10;  // 0.50 .. 0.95

struct ClassAp {
  std::string name;
  int num_gt = 0;                              // non-ignored gt boxes
  int num_dets = 0;                            // detections of the class (before the 100-per-frame cut)
  std::array<double, kNumIouThresholds> ap{};  // AP at each IoU threshold; -1 when the class has no gt
  double ap50 = -1;
  double ap50_95 = -1;
};

struct DetectionResult {
  std::vector<ClassAp> classes;
  double map50 = -1;  // mean over classes with gt; -1 if none has gt
  double map50_95 = -1;
};

// One "image" of the evaluation: one frame of one sequence.
struct DetectionImage {
  std::vector<BoxTlwh> gt;
  std::vector<char> gt_ignore;
  std::vector<BoxTlwh> dets;
  std::vector<double> scores;
};

// AP at the 10 thresholds for one class over its images (pycocotools evaluateImg + accumulate).
std::array<double, kNumIouThresholds> coco_average_precision(const std::vector<DetectionImage>& images);

// Detection files are read from each SequenceInput's tracker file (loaded as MotFileKind::kDetection).
[[nodiscard]] Expected<DetectionResult> evaluate_detections(const std::vector<SequenceInput>& sequences,
                                                            const ClassScheme& scheme);

std::string format_detection_table(const DetectionResult& result);
std::string format_detection_json(const DetectionResult& result);
std::string format_detection_csv(const DetectionResult& result);

}  // namespace usvt::eval
