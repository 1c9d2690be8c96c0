// Hand-checkable cases for each metric family and for the preprocessing rules.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "usvt/eval/detection.hpp"
#include "usvt/eval/mot_input.hpp"
#include "usvt/eval/trackeval.hpp"

namespace {

using usvt::eval::EvaluationResult;
using usvt::eval::MetricSet;
using usvt::eval::MotFileKind;
using usvt::eval::SequenceInput;

SequenceInput sequence(const std::string& name, int frames, const std::string& gt,
                       const std::string& tracker) {
  SequenceInput s;
  s.name = name;
  s.num_frames = frames;
  auto g = usvt::eval::parse_mot_file(gt, name + "/gt.txt", frames, MotFileKind::kGroundTruth);
  auto t = usvt::eval::parse_mot_file(tracker, name + ".txt", frames, MotFileKind::kTracker);
  REQUIRE(g.has_value());
  REQUIRE(t.has_value());
  s.gt = *g;
  s.tracker = *t;
  return s;
}

EvaluationResult run(const std::vector<SequenceInput>& seqs,
                     const usvt::eval::ClassScheme& scheme = usvt::eval::mot_challenge_scheme(),
                     bool preprocessing = true) {
  usvt::eval::EvalOptions options;
  options.preprocessing = preprocessing;
  auto result = usvt::eval::evaluate(seqs, scheme, options);
  REQUIRE(result.has_value());
  return *result;
}

double mean19(const usvt::eval::AlphaArray& a) {
  double s = 0;
  for (double v : a)
    s += v;
  return s / 19.0;
}

}  // namespace

TEST_CASE("box IoU follows TrackEval's x+w convention and zeroes empty boxes", "[eval][iou]") {
  const std::vector<usvt::BoxTlwh> gt = {{0, 0, 10, 10}, {0, 0, 0, 10}};
  const std::vector<usvt::BoxTlwh> tr = {{0, 0, 10, 10}, {5, 0, 10, 10}, {20, 20, 5, 5}};
  const auto iou = usvt::eval::box_iou_matrix(gt, tr);
  REQUIRE(iou.size() == 6);
  CHECK(iou[0] == 1.0);
  CHECK(iou[1] == Approx(50.0 / 150.0));
  CHECK(iou[2] == 0.0);
  CHECK(iou[3] == 0.0);  // zero-area gt
}

TEST_CASE("the HOTA alpha grid is 0.05 + k * 0.05", "[eval][hota]") {
  const auto alphas = usvt::eval::hota_alphas();
  CHECK(alphas[0] == 0.05);
  for (int k = 0; k < usvt::eval::kNumAlphas; ++k)
    CHECK(alphas[static_cast<std::size_t>(k)] == 0.05 + k * 0.05);
}

TEST_CASE("perfect tracking scores 1 on every family", "[eval][hota][clear][identity]") {
  const std::string gt = "1,1,0,0,10,10,1,1,1\n2,1,1,0,10,10,1,1,1\n1,2,50,50,10,10,1,1,1\n";
  const std::string tr = "1,7,0,0,10,10,0.9\n2,7,1,0,10,10,0.9\n1,8,50,50,10,10,0.9\n";
  const EvaluationResult r = run({sequence("s", 2, gt, tr)});
  const MetricSet& m = r.classes[0].combined;
  CHECK(mean19(m.hota.hota) == Approx(1.0));
  CHECK(m.hota.det_a[18] == 1.0);
  CHECK(m.hota.ass_a[0] == 1.0);
  CHECK(m.clear.mota == 1.0);
  CHECK(m.clear.motp == 1.0);
  CHECK(m.clear.mt == 2);
  CHECK(m.identity.idf1 == 1.0);
  CHECK(m.count.gt_ids == 2);
}

TEST_CASE("an id switch halves AssA and IDF1 and costs one IDSW", "[eval][hota][clear][identity]") {
  const std::string gt = "1,1,0,0,10,10,1,1,1\n2,1,0,0,10,10,1,1,1\n";
  const std::string tr = "1,1,0,0,10,10,1\n2,2,0,0,10,10,1\n";
  const MetricSet m = run({sequence("s", 2, gt, tr)}).classes[0].combined;
  // matches (g,t1) and (g,t2) once each: each pair's alignment is 1 / (2 + 1 - 1).
  CHECK(m.hota.ass_a[0] == 0.5);
  CHECK(m.hota.det_a[0] == 1.0);
  CHECK(m.hota.hota[0] == Approx(std::sqrt(0.5)));
  CHECK(m.clear.idsw == 1);
  CHECK(m.clear.mota == 0.5);  // (2 - 0 - 1) / 2
  CHECK(m.clear.frag == 0);
  CHECK(m.identity.idtp == 1);
  CHECK(m.identity.idf1 == 0.5);
}

TEST_CASE("a frame without tracker boxes does not fragment a track, an unmatched box does", "[eval][clear]") {
  const std::string gt = "1,1,0,0,10,10,1,1,1\n2,1,0,0,10,10,1,1,1\n3,1,0,0,10,10,1,1,1\n";
  SECTION("empty tracker frame: skipped, previous match kept") {
    const MetricSet m = run({sequence("s", 3, gt, "1,5,0,0,10,10,1\n3,5,0,0,10,10,1\n")}).classes[0].combined;
    CHECK(m.clear.frag == 0);
    CHECK(m.clear.fn == 1);
  }
  SECTION("a far-away box in the middle frame breaks the track") {
    const MetricSet m = run({sequence("s", 3, gt, "1,5,0,0,10,10,1\n2,6,80,80,5,5,1\n3,5,0,0,10,10,1\n")})
                            .classes[0]
                            .combined;
    CHECK(m.clear.frag == 1);
    CHECK(m.clear.fp == 1);
    CHECK(m.clear.idsw == 0);
  }
}

TEST_CASE("mostly tracked needs strictly more than 80 percent", "[eval][clear]") {
  std::string gt;
  std::string tr;
  for (int f = 1; f <= 5; ++f) {
    gt += std::to_string(f) + ",1,0,0,10,10,1,1,1\n";
    if (f != 3) tr += std::to_string(f) + ",1,0,0,10,10,1\n";
  }
  const MetricSet m = run({sequence("s", 5, gt, tr)}).classes[0].combined;
  CHECK(m.clear.mt == 0);  // 4 / 5 = 0.8 exactly
  CHECK(m.clear.pt == 1);
  CHECK(m.clear.ml == 0);
}

TEST_CASE("Identity counts IoU of exactly 0.5, CLEAR too", "[eval][identity][clear]") {
  // gt [0,10] x [0,10], tracker [0,10] x [0,5]... IoU = 50 / 100 = 0.5.
  const MetricSet m =
      run({sequence("s", 1, "1,1,0,0,10,10,1,1,1\n", "1,1,0,0,10,5,1\n")}).classes[0].combined;
  CHECK(m.identity.idtp == 1);
  CHECK(m.clear.tp == 1);
  CHECK(m.hota.tp[9] == 1);   // alpha 0.5
  CHECK(m.hota.tp[10] == 0);  // alpha 0.55
}

TEST_CASE("preprocessing removes tracker boxes on distractors and drops zero-marked gt",
          "[eval][preprocessing]") {
  // pedestrian at A, distractor (class 8) at B, zero-marked pedestrian at C; the tracker has boxes at A, B,
  // C.
  const std::string gt = "1,1,0,0,10,10,1,1,1\n1,2,40,0,10,10,1,8,1\n1,3,80,0,10,10,0,1,1\n";
  const std::string tr = "1,1,0,0,10,10,1\n1,2,40,0,10,10,1\n1,3,80,0,10,10,1\n";
  SECTION("with preprocessing") {
    const MetricSet m = run({sequence("s", 1, gt, tr)}).classes[0].combined;
    CHECK(m.clear.tp == 1);
    CHECK(m.clear.fp == 1);  // the box on the zero-marked pedestrian stays and is a false positive
    CHECK(m.count.gt_dets == 1);
    CHECK(m.count.dets == 2);
  }
  SECTION("without preprocessing every non-zero-marked gt row counts") {
    const MetricSet m =
        run({sequence("s", 1, gt, tr)}, usvt::eval::mot_challenge_scheme(), false).classes[0].combined;
    CHECK(m.count.gt_dets == 2);
    CHECK(m.clear.tp == 2);
    CHECK(m.clear.fp == 1);
  }
}

TEST_CASE("an invalid gt class is an error naming file and line when preprocessing",
          "[eval][preprocessing]") {
  const SequenceInput s = sequence("s", 1, "1,1,0,0,10,10,1,14,1\n", "1,1,0,0,10,10,1\n");
  auto result = usvt::eval::evaluate({s}, usvt::eval::mot_challenge_scheme(), {});
  REQUIRE_FALSE(result.has_value());
  CHECK_THAT(result.status().message(), Catch::Contains("s/gt.txt:1") && Catch::Contains("class 14"));
}

TEST_CASE("per-class evaluation filters gt and tracker rows by class", "[eval][classes]") {
  // A ship in gt, tracked with the class boat: a miss for ship and a false positive for boat.
  const SequenceInput s = sequence("s", 1, "1,1,0,0,10,10,1,1,1\n", "1,1,0,0,10,10,0.9,2,-1,-1\n");
  const EvaluationResult r = run({s}, usvt::eval::usvtrack_scheme(1));
  REQUIRE(r.classes.size() == 3);
  CHECK(r.classes[0].name == "ship");
  CHECK(r.classes[0].combined.clear.fn == 1);
  CHECK(r.classes[1].combined.clear.fp == 1);
  CHECK(r.detection_averaged.clear.fn == 1);
  CHECK(r.detection_averaged.clear.fp == 1);
  const EvaluationResult agnostic = run({s}, usvt::eval::usvtrack_scheme(1, true));
  CHECK(agnostic.classes[0].combined.clear.tp == 1);
}

TEST_CASE("sequences combine by summing counts, not by averaging scores", "[eval][combine]") {
  const SequenceInput good = sequence("a", 1, "1,1,0,0,10,10,1,1,1\n", "1,1,0,0,10,10,1\n");
  std::string gt;
  for (int i = 0; i < 3; ++i)
    gt += "1," + std::to_string(i + 1) + "," + std::to_string(i * 20) + ",0,10,10,1,1,1\n";
  const SequenceInput missed = sequence("b", 1, gt, "");
  const EvaluationResult r = run({missed, good});
  CHECK(r.sequences == std::vector<std::string>{"a", "b"});
  CHECK(r.classes[0].per_sequence[0].clear.mota == 1.0);
  CHECK(r.classes[0].per_sequence[1].clear.mota == 0.0);
  CHECK(r.classes[0].combined.clear.mota == 0.25);  // 1 TP of 4 gt, not the mean 0.5
  CHECK(r.classes[0].combined.hota.det_a[0] == 0.25);
}

TEST_CASE("an empty tracker gives TrackEval's early-exit values", "[eval][hota]") {
  const MetricSet m = run({sequence("s", 2, "1,1,0,0,10,10,1,1,1\n", "")}).classes[0].per_sequence[0];
  CHECK(m.hota.fn[0] == 1);
  CHECK(m.hota.loc_a[0] == 1.0);
  CHECK(m.hota.hota[0] == 0.0);
  CHECK(m.clear.ml == 1);
  CHECK(m.clear.mlr == 1.0);
  CHECK(m.clear.frames == 0);  // TrackEval does not set CLR_Frames on an early exit
  CHECK(m.identity.idfn == 1);
}

TEST_CASE("COCO AP: perfect, late true positive, no detections, no gt", "[eval][detection]") {
  usvt::eval::DetectionImage image;
  image.gt = {{0, 0, 10, 10}};
  image.gt_ignore = {0};
  SECTION("perfect detection") {
    image.dets = {{0, 0, 10, 10}};
    image.scores = {0.9};
    const auto ap = usvt::eval::coco_average_precision({image});
    CHECK(ap[0] == Approx(1.0));
    CHECK(ap[9] == Approx(1.0));
  }
  SECTION("a false positive ranked above the true positive") {
    image.dets = {{50, 50, 10, 10}, {0, 0, 10, 10}};
    image.scores = {0.9, 0.8};
    CHECK(usvt::eval::coco_average_precision({image})[0] == Approx(0.5));
  }
  SECTION("a loose box counts at 0.5 but not at 0.95") {
    image.dets = {{0, 0, 10, 6}};  // IoU 0.6
    image.scores = {0.9};
    const auto ap = usvt::eval::coco_average_precision({image});
    CHECK(ap[0] == Approx(1.0));
    CHECK(ap[2] == Approx(1.0));  // 0.60
    CHECK(ap[3] == 0.0);          // 0.65
  }
  SECTION("no detections") {
    CHECK(usvt::eval::coco_average_precision({image})[0] == 0.0);
  }
  SECTION("no gt") {
    image.gt.clear();
    image.gt_ignore.clear();
    CHECK(usvt::eval::coco_average_precision({image})[0] == -1.0);
  }
}

TEST_CASE("per-class evaluation rejects tracker rows without a valid class", "[eval][classes]") {
  const auto scheme = usvt::eval::usvtrack_scheme(1);
  SECTION("no class column") {
    const SequenceInput s = sequence("s", 1, "1,1,0,0,10,10,1,1,1\n", "1,1,0,0,10,10,0.9\n");
    auto result = usvt::eval::evaluate({s}, scheme, {});
    REQUIRE_FALSE(result.has_value());
    CHECK_THAT(result.status().message(), Catch::Contains("s.txt:1") && Catch::Contains("--class-agnostic"));
  }
  SECTION("class -1") {
    const SequenceInput s = sequence("s", 1, "1,1,0,0,10,10,1,1,1\n", "1,1,0,0,10,10,0.9,-1\n");
    auto result = usvt::eval::evaluate({s}, scheme, {});
    REQUIRE_FALSE(result.has_value());
    CHECK_THAT(result.status().message(), Catch::Contains("tracker class -1"));
  }
}

TEST_CASE("detection AP equals COCOeval's on the committed fixture", "[eval][detection][parity]") {
  const std::string dir = std::string(USVT_SOURCE_DIR) + "/tests/unit/eval/data/usvtrack_one_based";
  auto paths = usvt::eval::discover_sequences(dir + "/gt", dir + "/tracker");
  REQUIRE(paths.has_value());
  auto seqs = usvt::eval::load_sequences(*paths, MotFileKind::kDetection);
  REQUIRE(seqs.has_value());
  auto result = usvt::eval::evaluate_detections(*seqs, usvt::eval::usvtrack_scheme(1));
  REQUIRE(result.has_value());
  std::ifstream expected(dir + "/expected_coco_ap.txt");
  REQUIRE(expected.good());
  std::string name;
  std::size_t classes = 0;
  while (expected >> name) {
    const auto it = std::find_if(result->classes.begin(), result->classes.end(),
                                 [&](const usvt::eval::ClassAp& c) { return c.name == name; });
    REQUIRE(it != result->classes.end());
    for (std::size_t t = 0; t < usvt::eval::kNumIouThresholds; ++t) {
      double value = 0;
      expected >> value;
      INFO(name << " threshold " << t);
      CHECK(std::fabs(it->ap[t] - value) <= 1e-9);
    }
    ++classes;
  }
  CHECK(classes == 3);
  CHECK(result->map50 > 0.0);
}
