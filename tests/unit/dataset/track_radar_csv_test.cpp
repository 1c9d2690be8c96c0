// usvt-run's <seq>.radar.csv: written and read back, older files, and bad rows named by file:line and column.
#include <catch2/catch.hpp>

#include "usvt/dataset/track_radar_csv.hpp"

using usvt::dataset::format_track_radar_csv;
using usvt::dataset::parse_track_radar_csv;
using usvt::dataset::TrackRadarRow;

TEST_CASE("Track radar rows round-trip, with and without each group of fields", "[dataset][radar]") {
  TrackRadarRow a;
  a.frame = 7;
  a.id = 12;
  a.range_m = 52.1;
  a.bearing_deg = 4.2;
  a.x_m = 51.96;
  a.y_m = 3.815;
  a.world.valid = a.world.geodetic_valid = true;
  a.world.east_m = 120.5;
  a.world.speed_mps = 1.36;
  a.world.course_deg = 36.03;
  a.world.latitude_deg = 31.231;
  a.world.longitude_deg = 121.474;
  TrackRadarRow b = a;
  b.frame = 8;
  b.position_valid = false;
  b.world.geodetic_valid = false;
  TrackRadarRow c = a;
  c.frame = 9;
  c.world = {};
  auto rows = parse_track_radar_csv(format_track_radar_csv({a, b, c}), "t.radar.csv");
  REQUIRE(rows);
  REQUIRE(rows->size() == 3);
  CHECK((*rows)[0].x_m == Approx(51.96));
  CHECK((*rows)[0].world.valid);
  CHECK((*rows)[0].world.latitude_deg == Approx(31.231));
  CHECK_FALSE((*rows)[1].position_valid);
  CHECK((*rows)[1].world.valid);
  CHECK_FALSE((*rows)[1].world.geodetic_valid);
  CHECK((*rows)[2].position_valid);
  CHECK_FALSE((*rows)[2].world.valid);
}

TEST_CASE("Older 8-column track radar files read", "[dataset][radar]") {
  auto rows = parse_track_radar_csv(
      "frame,id,range_m,bearing_deg,x_m,y_m,velocity_x_mps,velocity_y_mps\n3,1,30.0,0.0,30.0,0.0,0.0,0.0\n",
      "old.csv");
  REQUIRE(rows);
  REQUIRE(rows->size() == 1);
  CHECK((*rows)[0].range_m == 30.0);
  CHECK_FALSE((*rows)[0].world.valid);
}

TEST_CASE("Bad track radar rows are named by file, line and column", "[dataset][radar]") {
  const std::string header = "frame,id,range_m,bearing_deg,x_m,y_m,velocity_x_mps,velocity_y_mps\n";
  auto bad_number = parse_track_radar_csv(header + "1,1,30,x,30,0,0,0\n", "r.csv");
  REQUIRE_FALSE(bad_number);
  CHECK(bad_number.status().message().find("r.csv:2") != std::string::npos);
  CHECK(bad_number.status().message().find("bearing_deg") != std::string::npos);
  auto half = parse_track_radar_csv(header + "1,1,30,,30,0,0,0\n", "r.csv");
  CHECK_FALSE(half);
  auto short_row = parse_track_radar_csv(header + "1,1,30\n", "r.csv");
  CHECK_FALSE(short_row);
  auto frame = parse_track_radar_csv(header + "1.5,1,30,0,30,0,0,0\n", "r.csv");
  REQUIRE_FALSE(frame);
  CHECK(frame.status().message().find("frame") != std::string::npos);
  CHECK_FALSE(parse_track_radar_csv("frame,id,x\n", "r.csv"));
  CHECK_FALSE(parse_track_radar_csv("", "r.csv"));
}
