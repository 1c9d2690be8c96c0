// Radar position errors of fusion tracks against the simulator's radar truth.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "usvt/bench/radar_error.hpp"

using namespace usvt::bench;

TEST_CASE("Radar errors pair each track row with the gt row it overlaps and bin by true range",
          "[bench][fusion]") {
  const auto path = std::filesystem::temp_directory_path() / "usvt_radar_truth_test.csv";
  {
    std::ofstream out(path);
    out << "frame,id,x_m,y_m,range_m,bearing_deg\n1,7,30.0,4.0,30.27,7.6\n1,8,120.0,0.0,120.0,0.0\n";
  }
  auto truth = load_radar_truth(path.string());
  REQUIRE(truth);
  REQUIRE(truth->present);
  std::vector<usvt::dataset::GtRow> gt(2);
  gt[0].frame = 1;
  gt[0].id = 7;
  gt[0].box = {100, 100, 50, 20};
  gt[1].frame = 1;
  gt[1].id = 8;
  gt[1].box = {400, 100, 20, 10};
  std::vector<usvt::dataset::TrackRow> tracks(3);
  tracks[0].frame = 1;
  tracks[0].id = 1;
  tracks[0].box = {102, 101, 50, 20};  // gt 7
  tracks[1].frame = 1;
  tracks[1].id = 2;
  tracks[1].box = {401, 100, 20, 10};  // gt 8
  tracks[2].frame = 1;
  tracks[2].id = 3;
  tracks[2].box = {800, 100, 20, 10};  // no gt: not measured
  const auto row = [](std::uint64_t id, double range, double x, double y) {
    usvt::pipeline::TrackRadarRow r;
    r.frame = 1;
    r.id = id;
    r.range_m = range;
    r.x_m = x;
    r.y_m = y;
    return r;
  };
  std::vector<usvt::pipeline::TrackRadarRow> radar{row(1, 29.0, 29.0, 3.0), row(2, 123.0, 123.0, 0.0),
                                                   row(3, 10.0, 10.0, 0.0)};
  const RadarErrors e = radar_errors(tracks, radar, gt, *truth);
  REQUIRE(e.position_m[0].size() == 1);
  CHECK(e.position_m[0][0] == Approx(std::hypot(1.0, 1.0)));
  CHECK(e.range_m[0][0] == Approx(1.27));
  REQUIRE(e.position_m[2].size() == 1);  // 120 m: the 100-150 m bin
  CHECK(e.position_m[2][0] == Approx(3.0));
  CHECK(e.position_m[1].empty());
  CHECK(median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(e.world_position_m[0].empty());  // no world columns in this truth file
  SECTION("world-frame state against latitude / longitude, speed and course") {
    {
      std::ofstream out(path);
      out << "frame,id,x_m,y_m,range_m,bearing_deg,latitude_deg,longitude_deg,speed_mps,course_deg\n"
             "1,7,30.0,4.0,30.27,7.6,30.5,114.3,3.0,350.0\n";
    }
    auto world_truth = load_radar_truth(path.string());
    REQUIRE(world_truth);
    usvt::pipeline::TrackRadarRow r = row(1, 29.0, 29.0, 3.0);
    r.world.valid = r.world.geodetic_valid = true;
    r.world.latitude_deg = 30.5 + 10.0 / 111195.0;  // about 10 m north
    r.world.longitude_deg = 114.3;
    r.world.speed_mps = 2.5;
    r.world.course_deg = 10.0;  // 20 deg from 350 across north
    r.world.position_std_m = 5.0;
    const RadarErrors w = radar_errors({tracks[0]}, {r}, {gt[0]}, *world_truth);
    REQUIRE(w.world_position_m[0].size() == 1);
    CHECK(w.world_position_m[0][0] == Approx(10.0).margin(0.05));
    CHECK(w.position_z[0][0] == Approx(2.0).margin(0.01));
    CHECK(w.speed_mps[0][0] == Approx(0.5));
    CHECK(w.course_deg[0][0] == Approx(20.0));
  }
  SECTION("no truth file: nothing measured, no error") {
    auto none =
        load_radar_truth((std::filesystem::temp_directory_path() / "usvt_no_such_truth.csv").string());
    REQUIRE(none);
    CHECK_FALSE(none->present);
  }
  SECTION("a bad row names file and line") {
    {
      std::ofstream out(path);
      out << "frame,id,x_m,y_m,range_m,bearing_deg\n1,7,30.0\n";
    }
    auto bad = load_radar_truth(path.string());
    REQUIRE_FALSE(bad);
    CHECK(bad.status().message().find(":2:") != std::string::npos);
  }
  std::filesystem::remove(path);
}
