// Offline radar evidence (usvt::offline_radar) against the in-process pipeline (usvt-run's library) on a
// small simulated sequence: the same det.txt, radar CSVs, calibration and configuration must give the same
// tracks with RCM.

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/pipeline/offline_radar.hpp"
#include "usvt/pipeline/runner.hpp"
#include "usvt/sim/generator.hpp"
#include "usvt/track/tracker.hpp"

namespace fs = std::filesystem;

namespace {

struct Fixture {
  usvt::dataset::SequencePaths paths;
  usvt::pipeline::PipelineConfig config;
  std::uint32_t frames = 0;
};

Fixture make_fixture() {
  const fs::path root = fs::temp_directory_path() / "usvt_track_offline_radar_test";
  fs::remove_all(root);
  usvt::sim::SuiteOverrides overrides;
  overrides.frames = 45;
  overrides.width_px = 640;
  overrides.height_px = 360;
  auto scenarios = usvt::sim::suite_scenarios("mini", 5, overrides);
  REQUIRE(scenarios);
  REQUIRE_FALSE(scenarios->empty());
  usvt::sim::GenerateOptions gen;
  gen.threads = 1;
  auto report = usvt::sim::generate_sequence(scenarios->front(), root.string(), gen);
  REQUIRE(report);
  auto dataset = usvt::dataset::Dataset::open(root.string());
  REQUIRE(dataset);
  auto paths = dataset->sequence(scenarios->front().name);
  REQUIRE(paths);
  auto config = usvt::pipeline::load_pipeline_config(std::string(USVT_SOURCE_DIR) + "/deploy/config");
  REQUIRE(config);
  config->detect.backend = usvt::detect::Backend::kFile;
  config->detect.score_threshold = 0.0;  // the offline reader keeps every row
  config->detect.max_detections = 100000;
  return {*paths, *config, report->frames};
}

std::vector<usvt::dataset::TrackRow> run_offline(const Fixture& f, const usvt::track::TrackerConfig& tc,
                                                 usvt::pipeline::OfflineRadarCounters& counters) {
  usvt::pipeline::OfflineRadarOptions options;
  options.radar_dir = f.paths.radar_dir;
  options.calib_path = f.paths.calib_yaml;
  options.timestamps_path = f.paths.timestamps;
  options.gps_path = f.paths.gps;
  options.imu_path = f.paths.imu;
  options.frames = f.frames;
  options.sync = f.config.sync;
  options.cluster = f.config.cluster;
  auto radar = usvt::pipeline::OfflineRadar::open(options);
  REQUIRE(radar);
  auto det = usvt::dataset::read_det(f.paths.det);
  REQUIRE(det);
  auto tracker = usvt::track::make_tracker(tc);
  REQUIRE(tracker);
  std::vector<usvt::dataset::TrackRow> rows;
  for (std::uint32_t frame = 1; frame <= f.frames; ++frame) {
    usvt::track::FrameInput input;
    input.frame = frame;
    for (const auto& r : det->rows)
      if (r.frame == frame)
        input.detections.push_back(usvt::Detection{
            r.box, r.class_id >= 0 ? r.class_id : f.config.detect.file.class_id, r.confidence});
    // The detector stage publishes by descending score (stable); the tracker sees that order in usvt-run.
    std::stable_sort(input.detections.begin(), input.detections.end(),
                     [](const usvt::Detection& a, const usvt::Detection& b) { return a.score > b.score; });
    (*radar)->fill(input);
    for (const auto& t : (*tracker)->update(input)) {
      rows.push_back(usvt::dataset::track_row(frame, t));
    }
  }
  counters = (*radar)->counters();
  return rows;
}

void require_same_rows(const std::vector<usvt::dataset::TrackRow>& a,
                       const std::vector<usvt::dataset::TrackRow>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("row " << k);
    CHECK(a[k].frame == b[k].frame);
    CHECK(a[k].id == b[k].id);
    CHECK(a[k].box.left == b[k].box.left);
    CHECK(a[k].box.top == b[k].box.top);
    CHECK(a[k].box.width == b[k].box.width);
    CHECK(a[k].box.height == b[k].box.height);
    CHECK(a[k].score == b[k].score);
    CHECK(a[k].class_id == b[k].class_id);
  }
}

}  // namespace

TEST_CASE("offline radar evidence gives usvt-run's RCM and fusion tracks on a simulated sequence",
          "[track][offline]") {
  Fixture f = make_fixture();
  const std::string mode = GENERATE(as<std::string>{}, "on", "fusion");
  for (const auto kind : {usvt::track::TrackerKind::kByteTrack, usvt::track::TrackerKind::kOcSort}) {
    INFO(usvt::track::to_string(kind) << " --rcm " << mode);
    usvt::track::TrackerConfig tc = f.config.track;
    tc.kind = kind;
    REQUIRE(usvt::track::apply_rcm_mode(tc, mode));
    f.config.track = tc;
    auto pipeline = usvt::pipeline::run_sequence(f.paths, f.config);
    REQUIRE(pipeline);
    REQUIRE(pipeline->stats.clusters > 0);  // the comparison is about radar evidence
    REQUIRE(pipeline->tracks.size() > 10);
    usvt::pipeline::OfflineRadarCounters counters;
    const auto offline = run_offline(f, tc, counters);
    CHECK(counters.clusters == pipeline->stats.clusters);
    CHECK(counters.radar_less_frames == pipeline->stats.radar_less_frames);
    require_same_rows(offline, pipeline->tracks);
  }
}

TEST_CASE("offline radar names a missing calibration, radar directory or timestamps file",
          "[track][offline]") {
  usvt::pipeline::OfflineRadarOptions options;
  options.radar_dir = "/nonexistent/radar";
  options.calib_path = "/nonexistent/calib.yaml";
  auto a = usvt::pipeline::OfflineRadar::open(options);
  REQUIRE_FALSE(a);
  CHECK(a.status().message().find("/nonexistent/radar") != std::string::npos);
  const fs::path dir = fs::temp_directory_path() / "usvt_track_offline_radar_errors";
  fs::create_directories(dir);
  options.radar_dir = dir.string();
  auto b = usvt::pipeline::OfflineRadar::open(options);
  REQUIRE_FALSE(b);
  CHECK(b.status().message().find("calib.yaml") != std::string::npos);
  options.timestamps_path = (dir / "stamps.txt").string();
  auto c = usvt::pipeline::OfflineRadar::open(options);
  REQUIRE_FALSE(c);
  CHECK(c.status().message().find("stamps.txt") != std::string::npos);
}
