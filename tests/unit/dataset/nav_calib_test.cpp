#include <cmath>

#include <catch2/catch.hpp>

#include "test_util.hpp"
#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dataset/nav_csv.hpp"

using namespace usvt;
using namespace usvt::dataset;

TEST_CASE("GPS CSV round trip", "[dataset][nav]") {
  std::vector<GpsFix> fixes(3);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    fixes[i].stamp_ns = 1669876543000000000LL + static_cast<std::int64_t>(i) * 100'000'000;
    fixes[i].latitude_deg = 31.2304161234567 + 1e-6 * static_cast<double>(i);
    fixes[i].longitude_deg = 121.4737019876543;
    fixes[i].altitude_m = 4.25;
    fixes[i].satellites = 12;
    fixes[i].true_heading_deg = 87.5;
    fixes[i].magnetic_heading_deg = 82.0;
    fixes[i].ground_speed_mps = 1.85 + 0.1 * static_cast<double>(i);
  }
  fixes[2].valid = false;
  const std::string dir = testing::scratch_dir("gps_round_trip");
  REQUIRE(write_gps_csv(dir + "/s.csv", fixes).is_ok());
  ParseReport report;
  auto back = read_gps_csv(dir + "/s.csv", &report);
  REQUIRE(back.has_value());
  CHECK(report.clean());
  REQUIRE(back->size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK((*back)[i].stamp_ns == fixes[i].stamp_ns);
    CHECK((*back)[i].latitude_deg == fixes[i].latitude_deg);
    CHECK((*back)[i].longitude_deg == fixes[i].longitude_deg);
    CHECK((*back)[i].altitude_m == fixes[i].altitude_m);
    CHECK((*back)[i].true_heading_deg == fixes[i].true_heading_deg);
    CHECK((*back)[i].ground_speed_mps == Approx(fixes[i].ground_speed_mps).epsilon(1e-14));
  }
  CHECK((*back)[0].satellites == 12);
  CHECK((*back)[0].valid);
  CHECK_FALSE((*back)[2].valid);
  CHECK((*back)[2].satellites == 0);
}

TEST_CASE("GPS CSV with knots only, reordered and bad rows", "[dataset][nav]") {
  ParseReport report;
  const std::string text =
      "longitude,latitude,timestamp,ground_speed_kn\r\n"
      "121.5,31.25,1669876543.25,10\r\n"
      "121.5,north,1669876543.35,10\r\n"
      "121.5,31.25\r\n";
  auto fixes = parse_gps_csv(text, "gps.csv", &report);
  REQUIRE(fixes.has_value());
  REQUIRE(fixes->size() == 1);
  CHECK((*fixes)[0].ground_speed_mps == Approx(10 * 1852.0 / 3600.0));
  CHECK((*fixes)[0].stamp_ns == 1669876543250000000LL);
  CHECK((*fixes)[0].valid);
  REQUIRE(report.messages().size() == 2);
  CHECK(report.messages()[0] == "gps.csv:3: latitude: 'north' is not a number");
  CHECK(report.messages()[1] == "gps.csv:4: expected 4 fields, got 2");

  auto missing = parse_gps_csv("timestamp,longitude\n", "gps.csv", &report);
  REQUIRE_FALSE(missing.has_value());
  CHECK(missing.status().message() == "gps.csv:1: missing required column 'latitude'");
}

TEST_CASE("IMU CSV round trip", "[dataset][nav]") {
  std::vector<ImuSample> samples(2);
  samples[0].stamp_ns = 20'000'000;
  samples[0].pitch_deg = 1.25;
  samples[0].roll_deg = -0.5;
  samples[0].yaw_deg = 359.9;
  samples[0].angular_velocity_radps[2] = 0.01;
  samples[0].linear_velocity_mps[0] = 2.5;
  samples[0].magnetic_field_ut[1] = 48.1;
  samples[1] = samples[0];
  samples[1].stamp_ns = 40'000'000;
  const std::string dir = testing::scratch_dir("imu_round_trip");
  REQUIRE(write_imu_csv(dir + "/s.csv", samples).is_ok());
  auto back = read_imu_csv(dir + "/s.csv");
  REQUIRE(back.has_value());
  REQUIRE(back->size() == 2);
  CHECK((*back)[1].stamp_ns == 40'000'000);
  CHECK((*back)[0].yaw_deg == 359.9);
  CHECK((*back)[0].angular_velocity_radps[2] == 0.01);
  CHECK((*back)[0].linear_velocity_mps[0] == 2.5);
  CHECK((*back)[0].magnetic_field_ut[1] == 48.1);

  ParseReport report;
  auto partial = parse_imu_csv("timestamp,yaw,pitch,roll\n0.02,10,1,2\n", "imu.csv", &report);
  REQUIRE(partial.has_value());
  CHECK((*partial)[0].yaw_deg == 10.0);
  CHECK(std::isnan((*partial)[0].angular_velocity_radps[0]));  // no rate columns: unknown, not zero
  CHECK((*partial)[0].linear_velocity_mps[0] == 0.0);
}

namespace {

Calibration sample_calibration() {
  Calibration c;
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  c.camera_matrix = {1000.5, 0.0, 960.25, 0.0, 1001.0, 540.75, 0.0, 0.0, 1.0};
  c.distortion = {-0.1, 0.01, 0.001, -0.002, 0.0005};
  // Radar x forward, y left, z up -> camera x right, y down, z forward, plus an offset.
  c.radar_to_camera = {0, -1, 0, 0.1, 0, 0, -1, 0.5, 1, 0, 0, -0.2, 0, 0, 0, 1};
  c.radar_time_offset_ns = -1500000;
  return c;
}

}  // namespace

TEST_CASE("calibration round trips in both forms", "[dataset][calib]") {
  const Calibration c = sample_calibration();
  const std::string dir = testing::scratch_dir("calib_round_trip");
  SECTION("YAML keeps every field") {
    REQUIRE(write_calibration_yaml(dir + "/s.yaml", c).is_ok());
    auto back = read_calibration_yaml(dir + "/s.yaml");
    REQUIRE(back.has_value());
    CHECK(back->image_width_px == 1920);
    CHECK(back->image_height_px == 1080);
    CHECK(back->camera_matrix == c.camera_matrix);
    CHECK(back->distortion == c.distortion);
    CHECK(back->radar_to_camera == c.radar_to_camera);
    CHECK(back->radar_time_offset_ns == c.radar_time_offset_ns);
    CHECK(back->source == dir + "/s.yaml");
  }
  SECTION("WaterScenes text keeps K and the extrinsic") {
    REQUIRE(write_calibration_txt(dir + "/000001.txt", c).is_ok());
    auto back = read_calibration_txt(dir + "/000001.txt");
    REQUIRE(back.has_value());
    CHECK(back->camera_matrix == c.camera_matrix);
    CHECK(back->radar_to_camera == c.radar_to_camera);
    CHECK(back->image_width_px == 0);
  }
}

TEST_CASE("WaterScenes calibration text is read as the dataset writes it", "[dataset][calib]") {
  SECTION("labels, spaces and P = K[I|0]") {
    const std::string text =
        "T_camera_radar: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\r\n"
        "P: 1200 0 960 0 0 1200 540 0 0 0 1 0\r\n";
    auto c = parse_calibration_txt(text, "calib/000001.txt");
    REQUIRE(c.has_value());
    CHECK(c->camera_matrix[0] == 1200.0);
    CHECK(c->camera_matrix[2] == 960.0);
    CHECK(c->camera_matrix[5] == 540.0);
  }
  SECTION("a non-zero last column of P is folded into the extrinsic") {
    // P = K [I | t] with t = (0.5, -0.25, 2).
    const double fx = 1000, fy = 900, cx = 640, cy = 360;
    const double tx = 0.5, ty = -0.25, tz = 2.0;
    const std::string text = "T: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\nP: " + std::to_string(fx) + " 0 " +
                             std::to_string(cx) + " " + std::to_string(fx * tx + cx * tz) + " 0 " +
                             std::to_string(fy) + " " + std::to_string(cy) + " " +
                             std::to_string(fy * ty + cy * tz) + " 0 0 1 " + std::to_string(tz) + "\n";
    auto c = parse_calibration_txt(text, "c.txt");
    REQUIRE(c.has_value());
    CHECK(c->radar_to_camera[3] == Approx(tx));
    CHECK(c->radar_to_camera[7] == Approx(ty));
    CHECK(c->radar_to_camera[11] == Approx(tz));
  }
  SECTION("malformed files are rejected with file:line") {
    auto short_line =
        parse_calibration_txt("T: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0\nP: 1 0 0 0 0 1 0 0 0 0 1 0\n", "c.txt");
    REQUIRE_FALSE(short_line.has_value());
    CHECK(short_line.status().message() ==
          "c.txt:1: radar-to-camera 4x4: expected 16 numbers after the label, got 15");
    auto word =
        parse_calibration_txt("T: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\nP: 1 0 0 0 0 one 0 0 0 0 1 0\n", "c.txt");
    REQUIRE_FALSE(word.has_value());
    CHECK(word.status().message() == "c.txt:2: projection 3x4: 'one' is not a number");
    auto missing = parse_calibration_txt("T: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n", "c.txt");
    REQUIRE_FALSE(missing.has_value());
    CHECK(missing.status().message() == "c.txt: missing the 3x4 line");
    auto rotated =
        parse_calibration_txt("T: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\nP: 0 1 0 0 1 0 0 0 0 0 1 0\n", "c.txt");
    REQUIRE_FALSE(rotated.has_value());
    CHECK(rotated.status().code() == StatusCode::kParseError);
    auto empty = parse_calibration_txt("", "c.txt");
    REQUIRE_FALSE(empty.has_value());
    auto file = read_calibration_txt("/nonexistent/calib/000001.txt");
    REQUIRE_FALSE(file.has_value());
    CHECK(file.status().code() == StatusCode::kNotFound);
  }
}

TEST_CASE("calibration YAML errors name key and line", "[dataset][calib]") {
  const std::string good = format_calibration_yaml(sample_calibration());
  SECTION("unknown key") {
    auto c = parse_calibration_yaml(good + "focal: 3\n", "c.yaml");
    REQUIRE_FALSE(c.has_value());
    CHECK(c.status().message() == "c.yaml:7: unknown key 'focal'");
  }
  SECTION("wrong list length") {
    auto c = parse_calibration_yaml(
        "image_width: 1\nimage_height: 1\ncamera_matrix: [1, 2]\nradar_to_camera: "
        "[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]\n",
        "c.yaml");
    REQUIRE_FALSE(c.has_value());
    CHECK(c.status().message() == "c.yaml:3: 'camera_matrix' must be a list of 9 numbers");
  }
  SECTION("missing key") {
    auto c = parse_calibration_yaml("image_width: 1\nimage_height: 1\ncamera_matrix: [1,0,0,0,1,0,0,0,1]\n",
                                    "c.yaml");
    REQUIRE_FALSE(c.has_value());
    CHECK(c.status().message() == "c.yaml: missing required key 'radar_to_camera'");
  }
  SECTION("syntax error") {
    auto c = parse_calibration_yaml("image_width: [1\n", "c.yaml");
    REQUIRE_FALSE(c.has_value());
    CHECK(c.status().code() == StatusCode::kParseError);
    CHECK(c.status().message().rfind("c.yaml:", 0) == 0);
  }
}
