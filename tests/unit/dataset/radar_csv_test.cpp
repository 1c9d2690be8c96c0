#include <algorithm>
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "test_util.hpp"
#include "usvt/dataset/radar_csv.hpp"

using namespace usvt;
using namespace usvt::dataset;

namespace {

RadarScan sample_scan(std::size_t points, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0F, 1.0F);
  RadarScan scan;
  scan.frame = 42;
  scan.stamp_ns = 1669876543123456789LL;
  for (std::size_t i = 0; i < points; ++i) {
    RadarPoint p;
    p.range_m = 100.0F + 99.0F * unit(rng);
    p.doppler_mps = 5.0F * unit(rng);
    p.azimuth_deg = 55.0F * unit(rng);
    p.elevation_deg = 22.0F * unit(rng);
    p.power_db = 15.0F + 10.0F * unit(rng);
    p.x_m = p.range_m * 0.9F;
    p.y_m = 30.0F * unit(rng);
    p.z_m = 2.0F * unit(rng);
    p.flags = kPointHasCompHeight | kPointHasCompVelocity;
    p.comp_height_m = 1.5F * unit(rng);
    p.comp_velocity_mps = 3.0F * unit(rng);
    if (i % 3 != 0) {
      p.u_px = 960.0F + 900.0F * unit(rng);
      p.v_px = 540.0F + 500.0F * unit(rng);
      p.flags |= kPointHasUv;
    }
    if (i % 2 == 0) {
      p.label = static_cast<std::int16_t>(i % 3);
      p.instance = static_cast<std::int32_t>(i % 7);
      p.flags |= kPointHasLabel | kPointHasInstance;
    }
    scan.points.push_back(p);
  }
  return scan;
}

void require_same_points(const RadarScan& a, const RadarScan& b) {
  REQUIRE(a.points.size() == b.points.size());
  CHECK(a.stamp_ns == b.stamp_ns);
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const RadarPoint& p = a.points[i];
    const RadarPoint& q = b.points[i];
    INFO("point " << i);
    CHECK(p.range_m == q.range_m);
    CHECK(p.doppler_mps == q.doppler_mps);
    CHECK(p.azimuth_deg == q.azimuth_deg);
    CHECK(p.elevation_deg == q.elevation_deg);
    CHECK(p.power_db == q.power_db);
    CHECK(p.x_m == q.x_m);
    CHECK(p.y_m == q.y_m);
    CHECK(p.z_m == q.z_m);
    CHECK(p.comp_height_m == q.comp_height_m);
    CHECK(p.comp_velocity_mps == q.comp_velocity_mps);
    CHECK(p.u_px == q.u_px);
    CHECK(p.v_px == q.v_px);
    CHECK(p.label == q.label);
    CHECK(p.instance == q.instance);
    CHECK(p.flags == q.flags);
  }
}

}  // namespace

TEST_CASE("radar CSV round trip is exact", "[dataset][radar]") {
  const RadarScan scan = sample_scan(500, 7);
  const std::string dir = testing::scratch_dir("radar_round_trip");
  for (const auto numbering : {ClassNumbering::kZeroBased, ClassNumbering::kOneBased}) {
    for (const bool index : {false, true}) {
      for (const bool rcs : {false, true}) {
        RadarCsvWriteOptions write;
        write.label_numbering = numbering;
        write.write_index_column = index;
        write.power_as_rcs = rcs;
        const std::string path = dir + "/000042.csv";
        REQUIRE(write_radar_csv(path, scan, write).is_ok());
        RadarCsvReadOptions read;
        read.label_numbering = numbering;
        ParseReport report;
        auto back = read_radar_csv(path, read, &report);
        REQUIRE(back.has_value());
        CHECK(report.clean());
        CHECK(back->frame == 42);
        require_same_points(scan, *back);
      }
    }
  }
}

TEST_CASE("radar CSV accepts real-format quirks", "[dataset][radar]") {
  ParseReport report;
  SECTION("named units, rcs, pandas index, column order, CRLF, missing optional columns") {
    const std::string text =
        "Unnamed: 0, x, y, z, range (m), doppler (radial m/s), azimuth (deg), elevation (deg), rcs, "
        "timestamp\r\n"
        "0, 10.5, -2, 0.5, 10.7, -0.3, -10.8, 2.7, 12.5, 1669876543.5\r\n"
        "1, 20, 1, 1, 20.05, 0.27, 2.9, 2.9, 9.25, 1669876543.5\r\n";
    auto scan = parse_radar_csv(text, "radar/s/000007.csv", {}, &report);
    REQUIRE(scan.has_value());
    CHECK(report.bad_rows() == 0);
    CHECK(scan->frame == 7);
    CHECK(scan->stamp_ns == 1669876543500000000LL);
    REQUIRE(scan->points.size() == 2);
    CHECK(scan->points[0].x_m == 10.5F);
    CHECK(scan->points[0].power_db == 12.5F);
    CHECK(scan->points[1].doppler_mps == 0.27F);
    CHECK(scan->points[0].flags == 0);
    CHECK(scan->points[0].label == -1);
  }
  SECTION("empty and NaN optional values mean absent") {
    const std::string text =
        ",timestamp,range,doppler,azimuth,elevation,power,x,y,z,comp_height,comp_velocity,u,v,label,"
        "instance\n"
        "0,5,1,0,0,0,10,1,0,0,0.5,,nan,nan,2.0,\n"
        "1,5,1,0,0,0,10,1,0,0,,0.25,100,200,,3\n";
    auto scan = parse_radar_csv(text, "000001.csv", {ClassNumbering::kOneBased}, &report);
    REQUIRE(scan.has_value());
    CHECK(report.clean());
    REQUIRE(scan->points.size() == 2);
    CHECK(scan->points[0].flags == (kPointHasCompHeight | kPointHasLabel));
    CHECK(scan->points[0].label == 1);
    CHECK(scan->points[1].flags == (kPointHasCompVelocity | kPointHasUv | kPointHasInstance));
    CHECK(scan->points[1].u_px == 100.0F);
    CHECK(scan->points[1].instance == 3);
    CHECK(scan->stamp_ns == 5'000'000'000LL);
  }
  SECTION("integer timestamps in ms, us and ns") {
    CHECK(parse_timestamp_ns("1669876543123").ns == 1669876543123000000LL);
    CHECK(parse_timestamp_ns("1669876543123456").ns == 1669876543123456000LL);
    CHECK(parse_timestamp_ns("1669876543123456789").ns == 1669876543123456789LL);
    CHECK(parse_timestamp_ns("1669876543").ns == 1669876543000000000LL);
    CHECK(parse_timestamp_ns("1669876543.000000001").ns == 1669876543000000001LL);
    CHECK(parse_timestamp_ns("1.5e2").ns == 150'000'000'000LL);
    CHECK_FALSE(parse_timestamp_ns("yesterday").ok);
    CHECK_FALSE(parse_timestamp_ns("").ok);
    CHECK(format_timestamp_s(1669876543000000001LL) == "1669876543.000000001");
    CHECK(format_timestamp_s(-1) == "-0.000000001");
    CHECK(parse_timestamp_ns(format_timestamp_s(-1)).ns == -1);
  }
  SECTION("an unknown column is ignored with a warning") {
    auto scan = parse_radar_csv("range,doppler,azimuth,elevation,power,x,y,z,snr\n1,0,0,0,1,1,0,0,7\n",
                                "f.csv", {}, &report);
    REQUIRE(scan.has_value());
    CHECK(scan->points.size() == 1);
    CHECK(report.warnings() == 1);
    CHECK(report.messages()[0] == "f.csv:1: warning: unknown column 'snr' ignored");
  }
  SECTION("zero-based labels are detected") {
    auto scan = parse_radar_csv(
        "range,doppler,azimuth,elevation,power,x,y,z,label\n1,0,0,0,1,1,0,0,0\n"
        "1,0,0,0,1,1,0,0,2\n",
        "f.csv", {}, &report);
    REQUIRE(scan.has_value());
    CHECK(scan->points[0].label == 0);
    CHECK(scan->points[1].label == 2);
  }
}

TEST_CASE("radar CSV double-precision option keeps the text's values row for row", "[dataset][radar]") {
  ParseReport report;
  RadarCsvDoubles doubles;
  SECTION("unit-suffixed headers, a byte-order mark, CRLF and 'velocity' as the doppler header") {
    const std::string text =
        "\xEF\xBB\xBFx [m],y [m],z [m],range (m),velocity [m/s],azimuth,elevation,rcs,comp_height\r\n"
        "10.1,0.3,-0.7,10.1,0.45,1.5,0,12,\r\n"
        "# a comment line is no point\r\n"
        "20.000000000000004,1e-3,0,20,-0.25,2,0,9,0.5\r\n";
    auto scan = parse_radar_csv(text, "000001.csv", {}, &report, &doubles);
    REQUIRE(scan.has_value());
    CHECK(report.clean());
    REQUIRE(scan->points.size() == 2);
    REQUIRE(doubles.x.size() == 2);
    CHECK(doubles.x[0] == 10.1);  // the double nearest the text, not the float widened
    CHECK(doubles.x[0] != static_cast<double>(scan->points[0].x_m));
    CHECK(doubles.x[1] == 20.000000000000004);
    CHECK(doubles.y[1] == 1e-3);
    CHECK(doubles.z[0] == -0.7);
    CHECK(doubles.doppler[0] == 0.45);
    CHECK(doubles.doppler[1] == -0.25);
    CHECK(doubles.power[0] == 12.0);
    CHECK(std::isnan(doubles.comp_height[0]));  // empty field
    CHECK(doubles.comp_height[1] == 0.5);
    CHECK(doubles.comp_velocity.size() == 2);
    CHECK(std::isnan(doubles.comp_velocity[0]));  // no such column
    CHECK(doubles.has_column("x"));
    CHECK(doubles.has_column("doppler"));
    CHECK(doubles.has_column("power"));
    CHECK_FALSE(doubles.has_column("comp_velocity"));
    CHECK_FALSE(doubles.has_column("velocity"));
  }
  SECTION("skipped rows have no entry, unknown columns are not listed") {
    const std::string text =
        "range,doppler,azimuth,elevation,power,x,y,z,comp_velocty\n"
        "1,0,0,0,1,1,0,0,7\n"
        "1,0,0,0,1,oops,0,0,7\n"
        "2,0,0,0,1,2,0,0,7\n";
    auto scan = parse_radar_csv(text, "f.csv", {}, &report, &doubles);
    REQUIRE(scan.has_value());
    CHECK(report.bad_rows() == 1);
    CHECK(report.warnings() == 1);
    REQUIRE(doubles.x.size() == 2);
    CHECK(doubles.x[1] == 2.0);
    CHECK(doubles.columns.size() == 8);
    CHECK_FALSE(doubles.has_column("comp_velocity"));
  }
}

TEST_CASE("radar CSV rejects malformed input", "[dataset][radar]") {
  ParseReport report;
  SECTION("missing required column is fatal and names it") {
    auto scan = parse_radar_csv("timestamp,range,doppler,azimuth,elevation,x,y,z\n", "r.csv", {}, &report);
    REQUIRE_FALSE(scan.has_value());
    CHECK(scan.status().code() == StatusCode::kParseError);
    CHECK(scan.status().message() == "r.csv:1: missing required column 'power'");
  }
  SECTION("empty file is fatal") {
    auto scan = parse_radar_csv("\n\n", "r.csv", {}, &report);
    REQUIRE_FALSE(scan.has_value());
    CHECK(scan.status().message() == "r.csv: empty file (no header line)");
  }
  SECTION("missing file is kNotFound") {
    auto scan = read_radar_csv("/nonexistent/radar/000001.csv");
    REQUIRE_FALSE(scan.has_value());
    CHECK(scan.status().code() == StatusCode::kNotFound);
    CHECK(scan.status().message().find("/nonexistent/radar/000001.csv") != std::string::npos);
  }
  SECTION("bad rows are skipped and reported with file:line") {
    const std::string text =
        "timestamp,range,doppler,azimuth,elevation,power,x,y,z,label\n"
        "1.0,1,0,0,0,1,1,0,0,1\n"
        "1.0,1,0,0,0,1,1,0\n"
        "1.0,1,0,zero,0,1,1,0,0,1\n"
        "1.0,1,0,0,0,nan,1,0,0,1\n"
        "soon,1,0,0,0,1,1,0,0,1\n"
        "1.0,1,0,0,0,1,,0,0,1\n"
        "1.0,1,0,0,0,1,1,0,0,1,,,\n"
        "1.0,1,0,0,0,1,1,0,0,7\n";
    auto scan = parse_radar_csv(text, "r.csv", {ClassNumbering::kOneBased}, &report);
    REQUIRE(scan.has_value());
    CHECK(scan->points.size() == 3);
    CHECK(report.bad_rows() == 5);
    CHECK(report.warnings() == 1);
    const auto& m = report.messages();
    REQUIRE(m.size() == 6);
    CHECK(m[0] == "r.csv:3: expected 10 fields, got 8");
    CHECK(m[1] == "r.csv:4: azimuth: 'zero' is not a number");
    CHECK(m[2] == "r.csv:5: power: non-finite value 'nan'");
    CHECK(m[3] == "r.csv:6: timestamp: 'soon' is not a timestamp");
    CHECK(m[4] == "r.csv:7: x: empty");
    CHECK(m[5] == "r.csv:9: warning: label 7 is not a class in one_based numbering, dropped");
    CHECK(scan->points[2].label == -1);
    CHECK((scan->points[2].flags & kPointHasLabel) == 0);
  }
}

// Speed is measured by BM_ParseRadarCsv (tests/bench/dataset), not here.
TEST_CASE("radar CSV of 5000 points parses every point", "[dataset][radar]") {
  const RadarScan original = sample_scan(5000, 11);
  ParseReport report;
  auto scan = parse_radar_csv(format_radar_csv(original), "000001.csv", {}, &report);
  REQUIRE(scan.has_value());
  REQUIRE(scan->points.size() == 5000);
  CHECK(report.clean());
  CHECK(scan->points.back().range_m == Approx(original.points.back().range_m).margin(1e-3));
}
