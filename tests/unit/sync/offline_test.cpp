// Offline mode over a small dataset written with usvt::dataset's writers.

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "sync_test_util.hpp"
#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/sync/offline.hpp"

namespace usvt::sync {
namespace {

namespace fs = std::filesystem;
using test::kMs;

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');)
    fields.push_back(f);
  return fields;
}

// 6 frames at 30 Hz; radar files for frames 1, 3, 5 (stamps +2 ms) and one duplicate of frame 5's scan in
// frame 6; GPS and IMU over the whole span.
fs::path write_dataset(const std::string& name, bool with_calibration) {
  const fs::path root =
      fs::temp_directory_path() / ("usvt_sync_offline_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(root);
  auto paths = dataset::SequencePaths::make(root.string(), dataset::Split::kTrain, "seqA");
  REQUIRE(paths.create_directories().is_ok());
  dataset::SeqInfo info;
  info.name = "seqA";
  info.frame_rate_hz = 30.0;
  info.seq_length = 6;
  info.im_width_px = 1000;
  info.im_height_px = 800;
  REQUIRE(dataset::write_seqinfo(paths.seqinfo, info).is_ok());
  const std::int64_t t0 = 1'700'000'000'000'000'000;
  std::vector<std::int64_t> stamps;
  for (int i = 0; i < 6; ++i)
    stamps.push_back(t0 + i * 33'333'333);
  REQUIRE(dataset::write_camera_timestamps(paths.timestamps, stamps).is_ok());
  for (const std::uint32_t frame : {1U, 3U, 5U, 6U}) {
    RadarScan scan = test::radar_scan(frame, stamps[frame == 6U ? 4 : frame - 1] + 2 * kMs, 2);
    scan.points[1].x_m = 0.2F;  // behind the camera (Z = x - 1)
    REQUIRE(dataset::write_radar_csv(paths.radar(frame), scan).is_ok());
  }
  std::vector<GpsFix> fixes;
  for (int i = 0; i < 4; ++i)
    fixes.push_back(test::gps_fix(t0 - 50 * kMs + i * 100 * kMs, 30.0, 120.0));
  REQUIRE(dataset::write_gps_csv(paths.gps, fixes).is_ok());
  std::vector<ImuSample> imu;
  for (int i = 0; i < 12; ++i)
    imu.push_back(test::imu_sample(t0 - 20 * kMs + i * 20 * kMs, 45.0));
  REQUIRE(dataset::write_imu_csv(paths.imu, imu).is_ok());
  if (with_calibration) {
    REQUIRE(dataset::write_calibration_yaml(paths.calib_yaml, test::test_calibration()).is_ok());
  }
  return root;
}

TEST_CASE("offline mode writes frames.csv, per-frame point files and counters", "[sync][offline]") {
  const fs::path root = write_dataset("ok", true);
  OfflineOptions options;
  options.dataset_root = root.string();
  options.sequence = "seqA";
  options.out_dir = (root / "out").string();
  auto result = run_offline(options);
  REQUIRE(result);
  CHECK(result->frames_written == 6);
  CHECK(result->radar_files == 4);
  CHECK(result->counters.stream(Stream::kRadar).duplicates == 1);  // frame 6's file holds frame 5's scan

  const auto lines = read_lines(root / "out" / "frames.csv");
  REQUIRE(lines.size() == 7);
  CHECK(lines[0] == frames_csv_header().substr(0, frames_csv_header().size() - 1));
  // Frames 1..6: radar at frames 1, 3, 5 (+2 ms); frames 2, 4, 6 are 31.3 ms from a scan: within 33.3 ms.
  const auto row1 = split(lines[1]);
  CHECK(row1[0] == "1");
  CHECK(row1[2] == "1");         // radar_frame
  CHECK(row1[4] == "-2000000");  // time_offset_ns
  CHECK(row1[7] == "2");         // points
  CHECK(row1[8] == "1");         // in image (the other is behind the camera)
  CHECK(row1[18] == "1");        // position_valid
  CHECK(row1[19] == "1");        // attitude_valid
  const auto row2 = split(lines[2]);
  CHECK(row2[2] == "1");  // frame 2 (33.3 ms) pairs with the scan at 2 ms (31.3 ms), not the one at 68.7 ms
  CHECK(fs::exists(root / "out" / "points" / "000001.csv"));
  const auto points = read_lines(root / "out" / "points" / "000001.csv");
  REQUIRE(points.size() == 3);
  CHECK(split(points[1]).back() == "1");
  CHECK(split(points[2]).back() == "0");
  CHECK(fs::exists(root / "out" / "counters.yaml"));
  fs::remove_all(root);
}

TEST_CASE("offline mode without a calibration fails naming the paths tried", "[sync][offline]") {
  const fs::path root = write_dataset("nocalib", false);
  OfflineOptions options;
  options.dataset_root = root.string();
  options.sequence = "seqA";
  options.out_dir = (root / "out").string();
  auto result = run_offline(options);
  REQUIRE_FALSE(result);
  CHECK_THAT(result.status().message(), Catch::Contains("calib"));
  CHECK_FALSE(fs::exists(root / "out" / "frames.csv"));
  fs::remove_all(root);
}

TEST_CASE("offline mode with an unknown sequence is an error naming it", "[sync][offline]") {
  const fs::path root = write_dataset("noseq", true);
  OfflineOptions options;
  options.dataset_root = root.string();
  options.sequence = "nope";
  options.out_dir = (root / "out").string();
  auto result = run_offline(options);
  REQUIRE_FALSE(result);
  CHECK_THAT(result.status().message(), Catch::Contains("nope"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace usvt::sync
