#include <catch2/catch.hpp>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "usvt/bench/bench.hpp"
#include "usvt/sim/scenario.hpp"

namespace fs = std::filesystem;
using usvt::bench::ConditionGroup;

namespace {

bool has(const std::vector<ConditionGroup>& groups, ConditionGroup g) {
  return std::find(groups.begin(), groups.end(), g) != groups.end();
}

usvt::bench::SequenceTruth truth_from(const std::string& gt_text, int frames) {
  usvt::bench::SequenceTruth truth;
  truth.name = "seq";
  truth.num_frames = frames;
  auto gt = usvt::eval::parse_mot_file(gt_text, "gt.txt", frames, usvt::eval::MotFileKind::kGroundTruth);
  REQUIRE(gt);
  truth.gt = std::move(*gt);
  return truth;
}

usvt::dataset::TrackRow track(std::uint32_t frame, int id, double left, int class_id) {
  usvt::dataset::TrackRow row;
  row.frame = frame;
  row.id = id;
  row.box = {left, 100.0, 40.0, 20.0};
  row.score = 0.9;
  row.class_id = class_id;
  return row;
}

// Ship (class 1) at x = 100 and boat (class 2) at x = 400 in frames 1..4.
const char* kGt =
    "1,1,100,100,40,20,1,1,1\n1,2,400,100,40,20,1,2,1\n"
    "2,1,100,100,40,20,1,1,1\n2,2,400,100,40,20,1,2,1\n"
    "3,1,100,100,40,20,1,1,1\n3,2,400,100,40,20,1,2,1\n"
    "4,1,100,100,40,20,1,1,1\n4,2,400,100,40,20,1,2,1\n";

}  // namespace

TEST_CASE("condition groups follow the scenario's light, weather, droplets and bridges", "[bench]") {
  auto night_rain = usvt::sim::preset("narrow_river_night_rain");
  REQUIRE(night_rain);
  const auto g1 = usvt::bench::condition_groups(*night_rain);
  CHECK(has(g1, ConditionGroup::kNight));
  CHECK(has(g1, ConditionGroup::kWeather));
  CHECK(has(g1, ConditionGroup::kDroplets));
  CHECK_FALSE(has(g1, ConditionGroup::kClear));

  usvt::sim::Scenario day;
  day.world.time_of_day = usvt::sim::TimeOfDay::kDay;
  day.world.weather = usvt::sim::Weather::kOvercast;
  day.world.lens_droplets = 0;
  SECTION("a day without degradation is clear") {
    CHECK(usvt::bench::condition_groups(day) == std::vector<ConditionGroup>{ConditionGroup::kClear});
  }
  SECTION("a bridge counts only when the ego comes near it") {
    day.duration_s = 40.0;
    day.ego.speed_mps = 1.0;
    day.world.bridge_distances_m = {160.0};  // closest approach 120 m
    CHECK(usvt::bench::condition_groups(day) == std::vector<ConditionGroup>{ConditionGroup::kClear});
    day.world.bridge_distances_m = {110.0};  // closest approach 70 m
    CHECK(usvt::bench::condition_groups(day) == std::vector<ConditionGroup>{ConditionGroup::kBridge});
  }
  SECTION("scripted encounters have their own group") {
    day.targets.encounters = 2;
    CHECK(usvt::bench::condition_groups(day) == std::vector<ConditionGroup>{ConditionGroup::kEncounters});
  }
  SECTION("nightfall is night, fog is weather") {
    day.world.time_of_day = usvt::sim::TimeOfDay::kNightfall;
    day.world.weather = usvt::sim::Weather::kFog;
    const auto g = usvt::bench::condition_groups(day);
    CHECK(has(g, ConditionGroup::kNight));
    CHECK(has(g, ConditionGroup::kWeather));
  }
}

TEST_CASE("perfect tracks score 100 and a class is scored on its own tracks", "[bench]") {
  const auto truth = truth_from(kGt, 4);
  SECTION("tracks equal to the gt") {
    std::vector<usvt::dataset::TrackRow> rows;
    for (std::uint32_t f = 1; f <= 4; ++f) {
      rows.push_back(track(f, 7, 100.0, 0));
      rows.push_back(track(f, 8, 400.0, 1));
    }
    auto m = usvt::bench::evaluate_tracks(truth, rows, "perfect");
    REQUIRE(m);
    const auto s = usvt::bench::scores_of(*m);
    CHECK(s.hota == Approx(100.0));
    CHECK(s.mota == Approx(100.0));
    CHECK(s.idf1 == Approx(100.0));
    CHECK(s.idsw == 0.0);
    CHECK(s.class_hota[0] == Approx(100.0));
    CHECK(s.class_hota[1] == Approx(100.0));
    CHECK(std::isnan(s.class_hota[2]));  // no vessel gt
  }
  SECTION("tracks on the boat only: boat perfect, ship missed, no false positives from the boat") {
    std::vector<usvt::dataset::TrackRow> rows;
    for (std::uint32_t f = 1; f <= 4; ++f)
      rows.push_back(track(f, 8, 400.0, 1));
    auto m = usvt::bench::evaluate_tracks(truth, rows, "boat only");
    REQUIRE(m);
    CHECK(m->per_class[0].clear.fp == 0.0);  // the boat track is not a ship track
    CHECK(m->per_class[0].clear.fn == 4.0);
    const auto s = usvt::bench::scores_of(*m);
    CHECK(s.class_hota[0] == Approx(0.0));
    CHECK(s.class_hota[1] == Approx(100.0));
    CHECK(s.mota == Approx(50.0));
  }
  SECTION("a track with the wrong class misses its gt's class and is a false positive in its own") {
    std::vector<usvt::dataset::TrackRow> rows;
    for (std::uint32_t f = 1; f <= 4; ++f) {
      rows.push_back(track(f, 7, 100.0, 2));  // the ship reported as a vessel
      rows.push_back(track(f, 8, 400.0, 1));
    }
    auto m = usvt::bench::evaluate_tracks(truth, rows, "wrong class");
    REQUIRE(m);
    CHECK(m->per_class[0].clear.fn == 4.0);
    CHECK(m->per_class[2].clear.fp == 4.0);
    const auto s = usvt::bench::scores_of(*m);
    CHECK(s.class_hota[0] == Approx(0.0));
    CHECK(s.class_hota[1] == Approx(100.0));
    CHECK(s.hota == Approx(100.0));  // class-agnostic: the box and id are right
  }
  SECTION("an id switch is counted and combined over sequences") {
    std::vector<usvt::dataset::TrackRow> rows;
    for (std::uint32_t f = 1; f <= 4; ++f) {
      rows.push_back(track(f, f <= 2 ? 7 : 9, 100.0, 0));
      rows.push_back(track(f, 8, 400.0, 1));
    }
    auto m = usvt::bench::evaluate_tracks(truth, rows, "switch");
    REQUIRE(m);
    CHECK(m->all.clear.idsw == 1.0);
    const auto combined = usvt::bench::combine({&*m, &*m});
    CHECK(combined.all.clear.idsw == 2.0);
    CHECK(usvt::bench::scores_of(combined).hota == Approx(usvt::bench::scores_of(*m).hota));
  }
}

TEST_CASE("detection AP is scored per class for class-aware detectors only", "[bench]") {
  const auto truth = truth_from(kGt, 4);
  std::vector<std::vector<usvt::bench::FrameDetectionList>> detections(1);
  for (int f = 0; f < 4; ++f) {
    usvt::bench::FrameDetectionList list;
    list.boxes = {{100.0, 100.0, 40.0, 20.0}, {400.0, 100.0, 40.0, 20.0}};
    list.scores = {0.9, 0.8};
    list.classes = {2, 1};  // the ship reported as a vessel
    detections[0].push_back(list);
  }
  SECTION("class-aware: the mislabelled ship is missed for ship and false for vessel") {
    const auto s = usvt::bench::score_detections("aware", {&truth}, detections, true);
    CHECK(s.ap50[0] == Approx(0.0));
    CHECK(s.ap50[1] == Approx(100.0));
    CHECK(s.agnostic_ap50 == Approx(100.0));
  }
  SECTION("class-less: every box counts against each class, the other classes' gt ignored") {
    const auto s = usvt::bench::score_detections("class-less", {&truth}, detections, false);
    CHECK(s.ap50[0] == Approx(100.0));
    CHECK(s.ap50[1] == Approx(100.0));
  }
}

TEST_CASE("tracking table shows RCM deltas in the paper's layout", "[bench]") {
  usvt::bench::TrackingRow base{"ByteTrack", "C", {}, false, {}};
  base.scores.class_hota = {50.0, 40.0, 30.0};
  base.scores.hota = 45.0;
  base.scores.mota = 60.0;
  base.scores.idf1 = 55.0;
  base.scores.idsw = 10;
  usvt::bench::TrackingRow rcm = base;
  rcm.label = "+ RCM";
  rcm.modalities = "C + R";
  rcm.has_baseline = true;
  rcm.baseline = base.scores;
  rcm.scores.hota = 46.25;
  rcm.scores.idsw = 7;
  rcm.scores.idf1 = 55.0 - 1e-9;
  const std::string table = usvt::bench::format_tracking_table({base, rcm});
  CHECK(table.find("| ByteTrack | C | 50.000 | 40.000 | 30.000 | 45.000 | 60.000 | 55.000 | 10 |") !=
        std::string::npos);
  CHECK(table.find("46.250 (+1.250)") != std::string::npos);
  CHECK(table.find("7 (-3)") != std::string::npos);
  CHECK(table.find("(+0.000)") != std::string::npos);  // a tiny negative difference is not "-0.000"
  CHECK(table.find("-0.000") == std::string::npos);
}

TEST_CASE("the benchmark on the mini suite is deterministic across thread counts", "[bench]") {
  const fs::path dir = fs::temp_directory_path() / "usvt_bench_test_mini";
  fs::remove_all(dir);
  auto base = usvt::pipeline::load_pipeline_config(std::string(USVT_SOURCE_DIR) + "/deploy/config");
  REQUIRE(base);
  usvt::bench::BenchOptions options;
  options.suite = "mini";
  options.seed = 3;
  options.data_dir = (dir / "data").string();
  options.out_dir = (dir / "out1").string();
  options.only = {"bytetrack", "bytetrack+rcm"};
  options.jobs = 1;
  auto first = usvt::bench::run_benchmark(options, *base);
  REQUIRE(first);
  CHECK(first->generated);
  REQUIRE(first->sequences.size() == 2);
  REQUIRE(first->variants.size() == 2);
  REQUIRE(first->detection.size() == 2);  // file and classic
  CHECK(first->detection[0].agnostic_ap50 > 0.0);
  CHECK(first->variants[0].problems == 0);

  options.jobs = 2;
  options.out_dir = (dir / "out2").string();
  auto second = usvt::bench::run_benchmark(options, *base);
  REQUIRE(second);
  CHECK_FALSE(second->generated);  // reused
  const std::string page1 = usvt::bench::format_results_markdown(*first, "chart.png", "cmd");
  const std::string page2 = usvt::bench::format_results_markdown(*second, "chart.png", "cmd");
  CHECK(page1 == page2);
  CHECK(page1.find("## Table IV") != std::string::npos);
  CHECK(page1.find("## Table III") != std::string::npos);
  CHECK(page1.find("mini-dock-night") != std::string::npos);

  const auto scores = usvt::bench::scores_of(first->variants[0].per_sequence[0]);
  CHECK(scores.hota > 10.0);  // the pipeline tracks something
  CHECK(scores.hota <= 100.0);

  const std::string chart = (dir / "chart.png").string();
  REQUIRE(usvt::bench::write_chart_png(*first, chart).is_ok());
  const cv::Mat image = cv::imread(chart);
  CHECK_FALSE(image.empty());

  SECTION("another seed gives other numbers") {
    options.seed = 4;
    options.data_dir = (dir / "data4").string();
    options.detection = false;
    options.only = {"bytetrack"};
    auto other = usvt::bench::run_benchmark(options, *base);
    REQUIRE(other);
    CHECK(usvt::bench::scores_of(other->variants[0].per_sequence[0]).hota != scores.hota);
  }
  fs::remove_all(dir);
}
