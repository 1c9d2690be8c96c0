// usvt-run's library on a dataset as public detections are shipped: det.txt, radar CSVs and calibration,
// without images. The file detector needs no pixels; a sequence whose every frame fails is an error.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/pipeline/runner.hpp"

namespace fs = std::filesystem;
using usvt::dataset::SequencePaths;
using usvt::pipeline::PipelineConfig;

namespace {

constexpr std::uint32_t kFrames = 12;
constexpr int kWidth = 320;
constexpr int kHeight = 180;
constexpr double kFocal = 200.0;
constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000;
constexpr std::int64_t kPeriodNs = 100'000'000;  // 10 Hz

// Two boats 40 m ahead, 10 m to either side, drifting 0.2 m per frame: radar position of boat b at frame f.
double boat_y(int boat, std::uint32_t frame) {
  return (boat == 0 ? 10.0 : -10.0) + 0.2 * static_cast<double>(frame);
}

// Radar x forward, y left, z up -> camera x right, y down, z forward; the boat's image box around it.
usvt::BoxTlwh boat_box(int boat, std::uint32_t frame) {
  const double u = kWidth / 2.0 - kFocal * boat_y(boat, frame) / 40.0;
  return usvt::BoxTlwh{u - 15.0, kHeight / 2.0 - 10.0, 30.0, 20.0};
}

usvt::Calibration calibration() {
  usvt::Calibration c;
  c.image_width_px = kWidth;
  c.image_height_px = kHeight;
  c.camera_matrix = {kFocal, 0, kWidth / 2.0, 0, kFocal, kHeight / 2.0, 0, 0, 1};
  c.radar_to_camera = {0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1};
  return c;
}

usvt::RadarScan radar_scan(std::uint32_t frame) {
  usvt::RadarScan scan;
  scan.frame = frame;
  scan.stamp_ns = kStartNs + static_cast<std::int64_t>(frame - 1) * kPeriodNs + 10'000'000;
  for (int boat = 0; boat < 2; ++boat) {
    for (int k = 0; k < 6; ++k) {  // DBSCAN's min_points is 5 in deploy/config
      usvt::RadarPoint p;
      p.x_m = static_cast<float>(40.0 + 0.3 * k);
      p.y_m = static_cast<float>(boat_y(boat, frame) + 0.2 * (k % 2));
      p.z_m = static_cast<float>(0.1 * k);
      p.range_m = std::hypot(p.x_m, p.y_m);
      p.azimuth_deg = static_cast<float>(std::atan2(p.y_m, p.x_m) * 57.29577951308232);
      p.doppler_mps = 0.5F;
      p.power_db = 15.0F;
      scan.points.push_back(p);
    }
  }
  return scan;
}

// A sequence in the USVTrack layout under `root`: seqinfo.ini, det/det.txt, radar/, calib/ and grey JPEGs.
SequencePaths write_sequence(const std::string& root) {
  fs::remove_all(root);
  const SequencePaths paths = SequencePaths::make(root, usvt::dataset::Split::kTest, "detonly");
  REQUIRE(paths.create_directories().is_ok());
  usvt::dataset::SeqInfo info;
  info.name = "detonly";
  info.frame_rate_hz = 10.0;
  info.seq_length = kFrames;
  info.im_width_px = kWidth;
  info.im_height_px = kHeight;
  REQUIRE(usvt::dataset::write_seqinfo(paths.seqinfo, info).is_ok());
  std::vector<usvt::dataset::DetRow> dets;
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(90, 110, 100)), jpeg);
  for (std::uint32_t f = 1; f <= kFrames; ++f) {
    for (int boat = 0; boat < 2; ++boat)
      dets.push_back({f, boat_box(boat, f), 0.9, -1, -1, -1, 1});
    REQUIRE(usvt::dataset::write_radar_csv(paths.radar(f), radar_scan(f)).is_ok());
    REQUIRE(usvt::dataset::write_file_bytes(paths.image_in(info, f), jpeg).is_ok());
  }
  REQUIRE(usvt::dataset::write_det(paths.det, dets).is_ok());
  REQUIRE(usvt::dataset::write_calibration_yaml(paths.calib_yaml, calibration()).is_ok());
  return paths;
}

void remove_images(const SequencePaths& paths) {
  for (const auto& entry : fs::directory_iterator(paths.image_dir)) {
    if (entry.path().extension() == ".jpg") fs::remove(entry.path());
  }
}

std::string scratch(const std::string& name) {
  return (fs::path(USVT_BINARY_DIR) / "test-scratch" / "run" / name).string();
}

PipelineConfig config_for(usvt::track::TrackerKind kind, usvt::detect::Backend backend) {
  auto config = usvt::pipeline::load_pipeline_config(std::string(USVT_SOURCE_DIR) + "/deploy/config");
  REQUIRE(config);
  config->detect.backend = backend;
  config->detect.motion.enabled = true;
  config->track.kind = kind;
  config->track.rcm.enabled = true;
  return *config;
}

void require_same_tracks(const std::vector<usvt::dataset::TrackRow>& a,
                         const std::vector<usvt::dataset::TrackRow>& b) {
  CHECK(usvt::dataset::format_tracks(a) == usvt::dataset::format_tracks(b));
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("the file detector runs a sequence without images, as with them", "[run][pipeline]") {
  const SequencePaths paths = write_sequence(scratch("file_detector"));
  const PipelineConfig config =
      config_for(usvt::track::TrackerKind::kByteTrack, usvt::detect::Backend::kFile);
  auto with_images = usvt::pipeline::run_sequence(paths, config);
  REQUIRE(with_images);
  remove_images(paths);
  auto without = usvt::pipeline::run_sequence(paths, config);
  REQUIRE(without);
  const auto& stats = without->stats;
  CHECK(stats.camera_frames == kFrames);
  CHECK(stats.frames_tracked == kFrames);
  CHECK(stats.frames_detected == kFrames);
  CHECK(stats.detections == 2 * kFrames);
  CHECK(stats.radar_scans == kFrames);
  CHECK(stats.clusters >= kFrames);  // the radar is used, not only the detections
  CHECK(stats.replay_errors == 0);
  CHECK(stats.detector_failures == 0);
  CHECK(without->tracks.size() >= 2 * (kFrames - 2));
  require_same_tracks(with_images->tracks, without->tracks);
}

TEST_CASE("BoT-SORT without images runs on, without camera-motion compensation", "[run][pipeline]") {
  const SequencePaths paths = write_sequence(scratch("botsort_no_images"));
  PipelineConfig config = config_for(usvt::track::TrackerKind::kBotSort, usvt::detect::Backend::kFile);
  config.track.botsort.camera_motion_compensation = true;
  config.track.cmc.mode = usvt::track::CmcMode::kImage;
  // With the (featureless, so motion-less) images read for the motion estimate ...
  auto with_images = usvt::pipeline::run_sequence(paths, config);
  REQUIRE(with_images);
  CHECK(with_images->stats.frames_detected == kFrames);
  remove_images(paths);
  // ... and without them: the same tracks, every frame tracked.
  auto without = usvt::pipeline::run_sequence(paths, config);
  REQUIRE(without);
  CHECK(without->stats.frames_detected == kFrames);
  CHECK(without->stats.replay_errors == 0);
  CHECK_FALSE(without->tracks.empty());
  require_same_tracks(with_images->tracks, without->tracks);
  config.track.botsort.camera_motion_compensation = false;
  auto uncompensated = usvt::pipeline::run_sequence(paths, config);
  REQUIRE(uncompensated);
  require_same_tracks(without->tracks, uncompensated->tracks);
}

TEST_CASE("a sequence whose every camera frame failed is an error, not an empty result", "[run][pipeline]") {
  const SequencePaths paths = write_sequence(scratch("all_frames_failed"));
  remove_images(paths);
  const PipelineConfig config =
      config_for(usvt::track::TrackerKind::kByteTrack, usvt::detect::Backend::kClassic);
  auto result = usvt::pipeline::run_sequence(paths, config);
  REQUIRE_FALSE(result);
  CHECK_THAT(result.status().message(),
             Catch::StartsWith("every camera frame failed: 0 of 12 read from " + paths.image_dir) &&
                 Catch::Contains("no tracks written"));
}

TEST_CASE("usvt-run exits non-zero when every frame of a sequence failed", "[run][cli]") {
  const std::string root = scratch("cli");
  const SequencePaths paths = write_sequence(root);
  remove_images(paths);
  const std::string base = std::string(USVT_RUN) + " --dataset " + root + " --config-dir " + USVT_SOURCE_DIR +
                           "/deploy/config --tracker bytetrack --rcm on --quiet --out " + root + "/out";
  const std::string log = root + "/log.txt";
  CHECK(std::system((base + " --detector file > " + log + " 2>&1").c_str()) == 0);
  CHECK_THAT(read_all(log), !Catch::Contains("camera frame 1 skipped"));
  const auto tracks = usvt::dataset::read_tracks(root + "/out/detonly.txt");
  REQUIRE(tracks);
  CHECK_FALSE(tracks->rows.empty());

  fs::remove(root + "/out/detonly.txt");
  CHECK(std::system((base + " --detector classic > " + log + " 2>&1").c_str()) != 0);
  const std::string failed = read_all(log);
  CHECK_THAT(failed, Catch::Contains("camera frame 1 skipped"));
  CHECK_THAT(failed, Catch::Contains("detonly: invalid argument: every camera frame failed"));
  CHECK_FALSE(fs::exists(root + "/out/detonly.txt"));
}

TEST_CASE("usvt-run names a missing seqinfo.ini of a sequence folder", "[run][cli]") {
  const std::string root = scratch("cli_no_seqinfo");
  const SequencePaths paths = write_sequence(root);
  fs::remove(paths.seqinfo);
  const std::string base = std::string(USVT_RUN) + " --dataset " + root + " --config-dir " + USVT_SOURCE_DIR +
                           "/deploy/config --detector file --quiet --out " + root + "/out";
  const std::string log = root + "/log.txt";
  CHECK(std::system((base + " --seq detonly > " + log + " 2>&1").c_str()) != 0);
  CHECK_THAT(read_all(log), Catch::Contains("sequence 'detonly': '" + paths.seqinfo + "' is missing"));
  CHECK(std::system((base + " > " + log + " 2>&1").c_str()) != 0);
  CHECK_THAT(read_all(log), Catch::Contains("not a sequence, skipped: '" + paths.seqinfo + "' is missing"));
}
