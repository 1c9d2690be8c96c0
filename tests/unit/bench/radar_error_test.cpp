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
  std::vector<usvt::pipeline::TrackRadarRow> radar{{1, 1, 29.0, 7.0, 29.0, 3.0, 0, 0},
                                                   {1, 2, 123.0, 0.0, 123.0, 0.0, 0, 0},
                                                   {1, 3, 10.0, 0.0, 10.0, 0.0, 0, 0}};
  const RadarErrors e = radar_errors(tracks, radar, gt, *truth);
  REQUIRE(e.position_m[0].size() == 1);
  CHECK(e.position_m[0][0] == Approx(std::hypot(1.0, 1.0)));
  CHECK(e.range_m[0][0] == Approx(1.27));
  REQUIRE(e.position_m[2].size() == 1);  // 120 m: the 100-150 m bin
  CHECK(e.position_m[2][0] == Approx(3.0));
  CHECK(e.position_m[1].empty());
  CHECK(median({3.0, 1.0, 2.0}) == 2.0);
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
