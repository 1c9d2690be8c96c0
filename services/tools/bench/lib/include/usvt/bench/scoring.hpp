#pragma once
// Scores of tracker output in the paper's Table IV layout, and detection AP in the Table III layout, computed
// with usvt::eval (TrackEval / COCOeval definitions).
//
// Detections from det.txt carry no class, so neither do the tracks. The combined columns (HOTA, MOTA, IDF1,
// IDSW) are therefore class-agnostic (every gt class as one). The per-class HOTA of class c evaluates the gt
// of class c with the other two classes as distractors, TrackEval's MOT17 rule: a track box matched (IoU >=
// 0.5) to a gt box of another class is removed in that frame instead of counting as a false positive.

#include <array>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/eval/detection.hpp"
#include "usvt/eval/trackeval.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::bench {

constexpr int kNumClasses = 3;  // ship, boat, vessel (file ids 1, 2, 3)
const char* class_name(int class_index);

// Ground truth of one sequence as usvt::eval reads it.
struct SequenceTruth {
  std::string name;
  int num_frames = 0;
  eval::MotFile gt;
};

// kNotFound/kParseError naming the file.
[[nodiscard]] Expected<SequenceTruth> load_truth(const std::string& name, const std::string& seqinfo_path,
                                                 const std::string& gt_path);

// Metrics of one tracker run on one sequence: per class (distractor rule) and class-agnostic.
struct SequenceMetrics {
  std::array<eval::MetricSet, kNumClasses> per_class;
  eval::MetricSet all;
};

// Errors: rows usvt::eval rejects (named file:line with `source`).
[[nodiscard]] Expected<SequenceMetrics> evaluate_tracks(const SequenceTruth& truth,
                                                        const std::vector<dataset::TrackRow>& tracks,
                                                        const std::string& source);

// TrackEval's combination over the given sequences (sums, then final fields).
SequenceMetrics combine(const std::vector<const SequenceMetrics*>& parts);

// The numbers of one table row, in percent (IDSW a count).
struct TrackingScores {
  std::array<double, kNumClasses> class_hota{};
  double hota = 0, mota = 0, idf1 = 0, idsw = 0;
  double det_a = 0, ass_a = 0;
};
TrackingScores scores_of(const SequenceMetrics& metrics);

// A row of a Table IV style table. With `baseline`, HOTA, MOTA, IDF1 and IDSW show "(+d)" deltas.
struct TrackingRow {
  std::string label;
  std::string modalities;  // "C" or "C + R"
  TrackingScores scores;
  bool has_baseline = false;
  TrackingScores baseline;
};

// Markdown table: Tracker | Modalities | Ship | Boat | Vessel | HOTA | MOTA | IDF1 | IDSW | DetA | AssA.
std::string format_tracking_table(const std::vector<TrackingRow>& rows);

// One frame of detections of a sequence, for detection AP.
struct FrameDetectionList {
  std::vector<BoxTlwh> boxes;
  std::vector<double> scores;
  std::vector<int> classes;  // 0-based; may be empty for a class-less detector
};

// AP of one detector over sequences, per class and class-agnostic. A class-aware detector is scored the COCO
// way (class c's detections against class c's gt). A class-less one (every box gets one configured class)
// cannot be scored on class: all its detections count against class c's gt with the other classes' gt
// ignored, so a class score is its recall-precision on that class alone.
struct DetectionScores {
  std::string detector;
  std::string modalities = "C";
  bool class_aware = false;
  std::array<double, kNumClasses> ap50{};
  std::array<double, kNumClasses> ap50_95{};
  double map50 = 0, map50_95 = 0;
  double agnostic_ap50 = 0, agnostic_ap50_95 = 0;
  std::size_t frames = 0, detections = 0;
};

// `detections[s][t]` are the detections of frame t+1 of truths[s].
DetectionScores score_detections(const std::string& detector, const std::vector<const SequenceTruth*>& truths,
                                 const std::vector<std::vector<FrameDetectionList>>& detections,
                                 bool class_aware);

// Markdown table: Detector | Modalities | Ship | Boat | Vessel | mAP50 | mAP50-95 | agnostic AP50 | frames.
std::string format_detection_table(const std::vector<DetectionScores>& rows);

// "12.345" (3 decimals), "-" for NaN.
std::string fixed3(double value);
// "(+1.234)" / "(-0.500)" / "(+0)" for counts.
std::string delta_text(double delta, bool is_count);

}  // namespace usvt::bench
