#pragma once
// TrackEval's MOT-challenge 2D-box evaluation (JonathonLuiten/TrackEval): preprocessing, HOTA, CLEAR,
// Identity and Count, per sequence, combined over sequences, and combined over classes, with TrackEval's
// exact definitions (alpha grid, eps comparisons, early exits, frame-skipping, scipy's assignment tie rules,
// numpy's summation order where it decides a comparison). docs/evaluation.md describes every rule.

#include <array>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/eval/mot_input.hpp"
#include "usvt/geometry/assignment.hpp"
#include "usvt/types/geometry.hpp"

namespace usvt::eval {

constexpr int kNumAlphas = 19;  // 0.05, 0.10, ..., 0.95
using AlphaArray = std::array<double, kNumAlphas>;
// TrackEval's grid np.arange(0.05, 0.99, 0.05): 0.05 + k * 0.05 in double.
AlphaArray hota_alphas();

// Which gt and tracker rows count for which class.
enum class ClassMode {
  kMotChallenge,   // TrackEval MOT17/MOT20: one class (pedestrian, id 1); tracker classes are not used
  kPerClass,       // USVTrack: each class separately, gt and tracker rows filtered by their class column
  kClassAgnostic,  // USVTrack: every valid gt class as one class "all", tracker classes ignored
};

struct EvalClass {
  std::string name;
  int file_id = 0;  // class id as written in the files
};

struct ClassScheme {
  ClassMode mode = ClassMode::kMotChallenge;
  std::vector<EvalClass> classes;        // evaluated classes, in output order
  std::vector<int> valid_file_ids;       // gt class ids allowed when preprocessing
  std::vector<int> distractor_file_ids;  // tracker boxes matched to these gt classes are removed
};

// TrackEval's MotChallenge2DBox classes: pedestrian 1, valid 1..13, distractors 2, 7, 8, 12 (+6 for MOT20).
ClassScheme mot_challenge_scheme(bool mot20 = false);
// ship/boat/vessel numbered first_id, first_id+1, first_id+2 (first_id 0 or 1); no distractor classes.
ClassScheme usvtrack_scheme(int first_id, bool class_agnostic = false);

// The first class id (0 or 1) of ship/boat/vessel in these gt files: 0 if any gt class is 0, 1 if any is 3
// (both: kInvalidArgument naming one line of each), else 1 with `ambiguous` set (only 1s and 2s, or no rows).
[[nodiscard]] Expected<int> detect_first_class_id(const std::vector<SequenceInput>& sequences,
                                                  bool& ambiguous);

struct EvalOptions {
  bool preprocessing = true;  // TrackEval's DO_PREPROC: distractor removal and gt class filter
};

// Box IoU of every gt (rows) with every tracker box (cols), row-major, with TrackEval's float operations.
std::vector<double> box_iou_matrix(const std::vector<BoxTlwh>& gt, const std::vector<BoxTlwh>& tracker);
// Same, into reused buffers (`area_buffer` is scratch).
void box_iou_matrix(const std::vector<BoxTlwh>& gt, const std::vector<BoxTlwh>& tracker,
                    std::vector<double>& iou, std::vector<double>& area_buffer);

// One sequence for one class after preprocessing; ids relabelled 0..n-1 in ascending order of the file ids.
struct PreparedFrame {
  std::vector<int> gt_ids;
  std::vector<int> tracker_ids;
  std::vector<double> similarity;  // gt_ids.size() x tracker_ids.size(), row-major
};
struct PreparedSequence {
  std::string name;
  std::vector<PreparedFrame> frames;
  int num_gt_ids = 0;
  int num_tracker_ids = 0;
  int num_gt_dets = 0;
  int num_tracker_dets = 0;
};

// Errors (kInvalidArgument, naming file:line): an invalid gt class while preprocessing; a tracker class other
// than 1 in kMotChallenge mode (TrackEval allows pedestrians only); in kPerClass mode a tracker file without
// a class column or a tracker class that is not one of the scheme's classes.
[[nodiscard]] Expected<PreparedSequence> prepare_sequence(const SequenceInput& input,
                                                          const ClassScheme& scheme, std::size_t class_index,
                                                          const EvalOptions& options,
                                                          geometry::LinearSumAssignmentSolver& solver);

struct HotaResult {
  AlphaArray hota{}, det_a{}, ass_a{}, det_re{}, det_pr{}, ass_re{}, ass_pr{}, loc_a{}, owta{};
  AlphaArray tp{}, fn{}, fp{};
  double hota0 = 0, loc_a0 = 0, hota_loc_a0 = 0;  // the alpha = 0.05 entries
};

struct ClearResult {
  double tp = 0, fn = 0, fp = 0, idsw = 0, mt = 0, pt = 0, ml = 0, frag = 0, frames = 0;
  double mota = 0, motp = 0, moda = 0, recall = 0, precision = 0, mtr = 0, ptr = 0, mlr = 0, smota = 0;
  double f1 = 0, fp_per_frame = 0, motal = 0, motp_sum = 0;
};

struct IdentityResult {
  double idtp = 0, idfn = 0, idfp = 0, idf1 = 0, idr = 0, idp = 0;
};

struct CountResult {
  double dets = 0, gt_dets = 0, ids = 0, gt_ids = 0;
};

struct MetricSet {
  HotaResult hota;
  ClearResult clear;
  IdentityResult identity;
  CountResult count;
};

HotaResult evaluate_hota(const PreparedSequence& seq, geometry::LinearSumAssignmentSolver& solver);
ClearResult evaluate_clear(const PreparedSequence& seq, geometry::LinearSumAssignmentSolver& solver);
IdentityResult evaluate_identity(const PreparedSequence& seq, geometry::LinearSumAssignmentSolver& solver);
CountResult evaluate_count(const PreparedSequence& seq);

// TrackEval's combine_sequences (sums, HOTA_TP-weighted AssA/AssRe/AssPr/LocA, then final fields).
MetricSet combine_sequences(const std::vector<MetricSet>& parts);
// combine_classes_class_averaged (ignore_empty_classes=False): counts summed, scores averaged over classes.
MetricSet combine_classes_class_averaged(const std::vector<MetricSet>& classes);
// combine_classes_det_averaged: as combine_sequences over classes.
MetricSet combine_classes_det_averaged(const std::vector<MetricSet>& classes);

struct ClassResult {
  std::string name;
  std::vector<MetricSet> per_sequence;  // in EvaluationResult::sequences order
  MetricSet combined;                   // COMBINED_SEQ
};

struct EvaluationResult {
  std::vector<std::string> sequences;
  std::vector<ClassResult> classes;
  bool has_class_combinations = false;  // more than one class: the two below are set
  MetricSet class_averaged;             // TrackEval's cls_comb_cls_av
  MetricSet detection_averaged;         // TrackEval's cls_comb_det_av
};

[[nodiscard]] Expected<EvaluationResult> evaluate(const std::vector<SequenceInput>& sequences,
                                                  const ClassScheme& scheme, const EvalOptions& options);

// Named fields in TrackEval's names (HOTA arrays as their mean over alphas, plus "HOTA(0)" etc.), in a stable
// order for tables, JSON and CSV.
struct NamedValue {
  std::string name;
  double value;
};
std::vector<NamedValue> summary_fields(const MetricSet& metrics);

}  // namespace usvt::eval
