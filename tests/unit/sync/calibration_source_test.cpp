// Bad calibration is a clear error naming the file and field, never an identity fallback; the file loader
// notices changes.

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

#include "sync_test_util.hpp"
#include "usvt/dataset/calibration_io.hpp"
#include "usvt/sync/calibration_source.hpp"
#include "usvt/sync/synchronizer.hpp"

namespace usvt::sync {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("usvt_sync_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

TEST_CASE("validate_calibration names the field of each defect", "[sync][calibration]") {
  CHECK(validate_calibration(test::test_calibration()).is_ok());
  auto message_for = [](auto mutate) {
    Calibration c = test::test_calibration();
    mutate(c);
    const Status s = validate_calibration(c);
    REQUIRE_FALSE(s.is_ok());
    CHECK(s.code() == StatusCode::kInvalidArgument);
    CHECK_THAT(s.message(), Catch::StartsWith("test_calibration: "));
    return s.message();
  };
  CHECK_THAT(message_for([](Calibration& c) { c.camera_matrix[0] = 0.0; }), Catch::Contains("camera_matrix"));
  CHECK_THAT(message_for([](Calibration& c) { c.radar_to_camera = {}; }), Catch::Contains("radar_to_camera"));
  CHECK_THAT(message_for([](Calibration& c) { c.camera_matrix = {}; }), Catch::Contains("camera_matrix"));
  CHECK_THAT(message_for([](Calibration& c) { c.radar_to_camera[0] = 2.0; }), Catch::Contains("orthonormal"));
  CHECK_THAT(message_for([](Calibration& c) { c.radar_to_camera[1] = -c.radar_to_camera[1]; }),
             Catch::Contains("reflection"));
  CHECK_THAT(message_for([](Calibration& c) { c.distortion[1] = std::numeric_limits<double>::quiet_NaN(); }),
             Catch::Contains("distortion[1]"));
  CHECK_THAT(message_for([](Calibration& c) { c.image_width_px = 0; }), Catch::Contains("image size"));
}

TEST_CASE("a rejected calibration leaves the synchronizer without one, not with identity",
          "[sync][calibration]") {
  Synchronizer sync(SyncConfig{});
  Calibration zero = test::test_calibration();
  zero.radar_to_camera = {};
  CHECK_FALSE(sync.set_calibration(zero).is_ok());
  CHECK_FALSE(sync.has_calibration());
  REQUIRE(sync.set_calibration(test::test_calibration()).is_ok());
  CHECK(sync.calibration_revision() == 1);
  CHECK_FALSE(sync.set_calibration(zero).is_ok());
  CHECK(sync.has_calibration());  // the good one stays
  CHECK(sync.calibration_revision() == 1);
}

TEST_CASE("a missing calibration file is an error naming the path", "[sync][calibration]") {
  CalibrationFile file("/nonexistent/dir/calib.yaml");
  auto calib = file.load();
  REQUIRE_FALSE(calib);
  CHECK(calib.status().code() == StatusCode::kNotFound);
  CHECK_THAT(calib.status().message(), Catch::Contains("/nonexistent/dir/calib.yaml"));
}

TEST_CASE("a malformed calibration file is an error naming the file and the key", "[sync][calibration]") {
  const fs::path dir = scratch_dir("malformed");
  const fs::path path = dir / "calib.yaml";
  write_text(path,
             "image_width: 1000\nimage_height: 800\nradar_to_camera: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, "
             "0, 0, 0, 1]\n");  // no camera_matrix
  CalibrationFile file(path.string());
  auto calib = file.load();
  REQUIRE_FALSE(calib);
  CHECK_THAT(calib.status().message(), Catch::Contains(path.string()));
  CHECK_THAT(calib.status().message(), Catch::Contains("camera_matrix"));
  fs::remove_all(dir);
}

TEST_CASE("a text calibration without image size needs one from the options", "[sync][calibration]") {
  const fs::path dir = scratch_dir("txt");
  const fs::path path = dir / "000001.txt";
  REQUIRE(dataset::write_calibration_txt(path.string(), test::test_calibration()).is_ok());
  {
    CalibrationFile file(path.string());
    auto calib = file.load();
    REQUIRE_FALSE(calib);
    CHECK_THAT(calib.status().message(), Catch::Contains("image size"));
  }
  CalibrationFile file(path.string(), CalibrationFile::Options{1000, 800});
  auto calib = file.load();
  REQUIRE(calib);
  CHECK(calib->camera_matrix[0] == Approx(500.0));
  CHECK(calib->radar_to_camera[11] == Approx(-1.0));
  fs::remove_all(dir);
}

TEST_CASE("the calibration file is reloaded when it changes, and a bad change is reported",
          "[sync][calibration]") {
  const fs::path dir = scratch_dir("reload");
  const fs::path path = dir / "calib.yaml";
  REQUIRE(dataset::write_calibration_yaml(path.string(), test::test_calibration()).is_ok());
  CalibrationFile file(path.string());
  auto first = file.load();
  REQUIRE(first);
  auto unchanged = file.reload_if_changed();
  REQUIRE(unchanged);
  CHECK_FALSE(unchanged->has_value());

  Calibration moved = test::test_calibration();
  moved.radar_to_camera[3] = 0.25;
  moved.radar_time_offset_ns = 12'000'000;
  REQUIRE(dataset::write_calibration_yaml(path.string(), moved).is_ok());
  // Make the change visible even on a coarse file-time clock.
  fs::last_write_time(path, fs::last_write_time(path) + std::chrono::seconds(2));
  auto changed = file.reload_if_changed();
  REQUIRE(changed);
  REQUIRE(changed->has_value());
  CHECK((*changed)->radar_to_camera[3] == Approx(0.25));
  CHECK((*changed)->radar_time_offset_ns == 12'000'000);

  write_text(path, "image_width: [oops\n");
  fs::last_write_time(path, fs::last_write_time(path) + std::chrono::seconds(4));
  auto bad = file.reload_if_changed();
  CHECK_FALSE(bad);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace usvt::sync
