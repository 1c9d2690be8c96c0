#include <array>
#include <cmath>
#include <cstdio>
#include <string>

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
          "c.txt:1: radar-to-camera 3x4 or 4x4: expected 12 or 16 numbers after the label, got 15");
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

namespace {

// (u, v) of radar point (x, y, z) through the calibration read: K T [x y z 1].
std::array<double, 2> project(const Calibration& c, double x, double y, double z) {
  const auto& t = c.radar_to_camera;
  const double p[3] = {t[0] * x + t[1] * y + t[2] * z + t[3], t[4] * x + t[5] * y + t[6] * z + t[7],
                       t[8] * x + t[9] * y + t[10] * z + t[11]};
  const auto& k = c.camera_matrix;
  const double w = k[6] * p[0] + k[7] * p[1] + k[8] * p[2];
  return {(k[0] * p[0] + k[1] * p[1] + k[2] * p[2]) / w, (k[3] * p[0] + k[4] * p[1] + k[5] * p[2]) / w};
}

// (u, v) by KITTI's chain P2 R0_rect Tr [x y z 1] (row-major P 3x4, R 3x3, Tr 3x4).
std::array<double, 2> project_kitti(const std::array<double, 12>& p2, const std::array<double, 9>& r0,
                                    const std::array<double, 12>& tr, double x, double y, double z) {
  double cam[3];
  for (int i = 0; i < 3; ++i)
    cam[i] = tr[i * 4] * x + tr[i * 4 + 1] * y + tr[i * 4 + 2] * z + tr[i * 4 + 3];
  double rect[4] = {0, 0, 0, 1};
  for (int i = 0; i < 3; ++i)
    rect[i] = r0[i * 3] * cam[0] + r0[i * 3 + 1] * cam[1] + r0[i * 3 + 2] * cam[2];
  double uvw[3];
  for (int i = 0; i < 3; ++i)
    uvw[i] =
        p2[i * 4] * rect[0] + p2[i * 4 + 1] * rect[1] + p2[i * 4 + 2] * rect[2] + p2[i * 4 + 3] * rect[3];
  return {uvw[0] / uvw[2], uvw[1] / uvw[2]};
}

template <std::size_t N>
std::string numbers_text(const std::array<double, N>& values) {
  std::string out;
  char buffer[32];
  for (const double v : values) {
    std::snprintf(buffer, sizeof(buffer), " %.12e", v);
    out += buffer;
  }
  return out;
}

}  // namespace

TEST_CASE("KITTI-style calibration lines are read by label", "[dataset][calib]") {
  // Made-up values in the layout of KITTI's object calib files and of radar-camera datasets converted to it:
  // four camera projections, the rectifying rotation, a 3x4 extrinsic whose "velo" slot holds the radar.
  const std::array<double, 12> p0 = {721.5, 0, 609.6, 0, 0, 721.5, 172.9, 0, 0, 0, 1, 0};
  const std::array<double, 12> p2 = {721.5, 0, 609.6, 44.86, 0, 721.5, 172.9, 0.2164, 0, 0, 1, 0.002746};
  const double a = 0.01;  // small rotation about the camera's y axis
  const std::array<double, 9> r0 = {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
  const std::array<double, 12> tr = {0.0012,   -0.99998, -0.0063, -0.021, 0.0219, 0.0063,
                                     -0.99974, 0.754,    0.99976, 0.0011, 0.0219, -0.12};
  const std::array<double, 12> imu = {1, 0, 0, -0.81, 0, 1, 0, 0.32, 0, 0, 1, -0.8};
  SECTION("P2, R0_rect and Tr_velo_to_cam (3x4) give KITTI's projection") {
    const std::string text = "P0:" + numbers_text(p0) + "\nP1:" + numbers_text(p0) +
                             "\nP2:" + numbers_text(p2) + "\nP3:" + numbers_text(p0) +
                             "\nR0_rect:" + numbers_text(r0) + "\nTr_velo_to_cam:" + numbers_text(tr) +
                             "\nTr_imu_to_velo:" + numbers_text(imu) + "\n";
    auto c = parse_calibration_txt(text, "calib/000123.txt");
    REQUIRE(c.has_value());
    CHECK(c->radar_to_camera[12] == 0.0);
    CHECK(c->radar_to_camera[15] == 1.0);
    for (const auto& xyz : {std::array<double, 3>{12.0, 1.5, -0.4}, std::array<double, 3>{40.0, -6.0, 1.0},
                            std::array<double, 3>{5.0, 0.2, 0.3}}) {
      const auto ours = project(*c, xyz[0], xyz[1], xyz[2]);
      const auto kitti = project_kitti(p2, r0, tr, xyz[0], xyz[1], xyz[2]);
      CHECK(ours[0] == Approx(kitti[0]).epsilon(1e-12));
      CHECK(ours[1] == Approx(kitti[1]).epsilon(1e-12));
    }
  }
  SECTION("a radar label wins over Tr_velo_to_cam, in any order, and labels ignore case") {
    const std::array<double, 12> radar = {0, -1, 0, 0.5, 0, 0, -1, 1.25, 1, 0, 0, -2};
    const std::string text = "tr_radar_to_cam:" + numbers_text(radar) +
                             "\nTr_velo_to_cam:" + numbers_text(tr) + "\nP2:" + numbers_text(p2) + "\n";
    auto c = parse_calibration_txt(text, "c.txt");
    REQUIRE(c.has_value());
    const auto ours = project(*c, 20.0, 1.0, 0.5);
    const auto kitti = project_kitti(p2, {1, 0, 0, 0, 1, 0, 0, 0, 1}, radar, 20.0, 1.0, 0.5);
    CHECK(ours[0] == Approx(kitti[0]).epsilon(1e-12));
    CHECK(ours[1] == Approx(kitti[1]).epsilon(1e-12));
  }
  SECTION("the file the writer writes reads by its labels, also as a 4x4 with P last") {
    auto c = parse_calibration_txt(
        "P: 1000 0 640 0 0 1000 360 0 0 0 1 0\n"
        "Tr_radar_to_camera: 0 -1 0 0 0 0 -1 0 1 0 0 0 0 0 0 1\n",
        "c.txt");
    REQUIRE(c.has_value());
    CHECK(c->camera_matrix[0] == 1000.0);
    CHECK(c->radar_to_camera[8] == 1.0);
  }
  SECTION("a 3x4 extrinsic by position (WaterScenes form)") {
    auto c = parse_calibration_txt("T: 0 -1 0 0.5 0 0 -1 0 1 0 0 0\nK: 1000 0 640 0 0 1000 360 0 0 0 1 0\n",
                                   "c.txt");
    REQUIRE(c.has_value());
    CHECK(c->radar_to_camera[3] == 0.5);
    CHECK(c->radar_to_camera[12] == 0.0);
    CHECK(c->radar_to_camera[15] == 1.0);
  }
  SECTION("errors name the file, the line and the label") {
    auto no_extrinsic =
        parse_calibration_txt("P0:" + numbers_text(p0) + "\nP2:" + numbers_text(p2) + "\n", "c.txt");
    REQUIRE_FALSE(no_extrinsic.has_value());
    CHECK(no_extrinsic.status().message() ==
          "c.txt: no radar-to-camera line (Tr_radar_to_cam:, Tr_radar_to_camera: or Tr_velo_to_cam:); labels "
          "found: P0, P2");
    auto no_projection = parse_calibration_txt(
        "P0:" + numbers_text(p0) + "\nTr_velo_to_cam:" + numbers_text(tr) + "\n", "c.txt");
    REQUIRE_FALSE(no_projection.has_value());
    CHECK(no_projection.status().message() ==
          "c.txt: no projection line (P2: or P:); labels found: P0, Tr_velo_to_cam");
    auto short_line = parse_calibration_txt(
        "P2:" + numbers_text(p2) + "\nTr_radar_to_cam: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0\n", "c.txt");
    REQUIRE_FALSE(short_line.has_value());
    CHECK(short_line.status().message() ==
          "c.txt:2: radar-to-camera Tr_radar_to_cam (3x4 or 4x4): expected 12 or 16 numbers after the label, "
          "got "
          "15");
    auto twice = parse_calibration_txt("P2:" + numbers_text(p2) + "\nTr_velo_to_cam:" + numbers_text(tr) +
                                           "\n\nP2:" + numbers_text(p2) + "\n",
                                       "c.txt");
    REQUIRE_FALSE(twice.has_value());
    CHECK(twice.status().message() == "c.txt:4: second 'P2:' line (first on line 1)");
    auto rect = parse_calibration_txt(
        "P2:" + numbers_text(p2) + "\nR0_rect: 1 0 0 0 1 0 0 0\nTr_velo_to_cam:" + numbers_text(tr) + "\n",
        "c.txt");
    REQUIRE_FALSE(rect.has_value());
    CHECK(rect.status().message() ==
          "c.txt:2: rectification R0_rect 3x3: expected 9 numbers after the label, got 8");
    auto unlabelled =
        parse_calibration_txt("P2:" + numbers_text(p2) + "\n" + numbers_text(tr) + "\n", "c.txt");
    REQUIRE_FALSE(unlabelled.has_value());
    CHECK(unlabelled.status().message() ==
          "c.txt:2: a line without a label in a file whose lines are read by label");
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
