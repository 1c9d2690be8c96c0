// det.txt class field (11th, one-based): written by the simulator, read with a default when absent, and
// published by the file detector backend.

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "usvt/dataset/mot.hpp"
#include "usvt/detect/config.hpp"
#include "usvt/detect/detector.hpp"

namespace fs = std::filesystem;

TEST_CASE("det.txt rows without a class field read as no class, old 7- and 10-field files stay readable",
          "[track][det]") {
  usvt::dataset::ParseReport report;
  auto det =
      usvt::dataset::parse_det("1,-1,10,20,30,40,0.9\n2,-1,10,20,30,40,0.8,-1,-1,-1\n", "old.txt", &report);
  REQUIRE(det);
  REQUIRE(det->rows.size() == 2);
  CHECK(det->rows[0].class_id == -1);
  CHECK(det->rows[1].class_id == -1);
  CHECK(report.bad_rows() == 0);
  // Written back without a class field when no row has one.
  CHECK(usvt::dataset::format_det(det->rows).find(",-1,-1,-1\n") != std::string::npos);
}

TEST_CASE("det.txt class field round-trips one-based and rejects ids that are no class", "[track][det]") {
  std::vector<usvt::dataset::DetRow> rows(3);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rows[k].frame = 1;
    rows[k].box = {1.0, 2.0, 3.0, 4.0};
    rows[k].confidence = 0.5;
  }
  rows[0].class_id = 0;   // ship -> 1 in the file
  rows[1].class_id = 2;   // vessel -> 3
  rows[2].class_id = -1;  // none -> -1
  const std::string text = usvt::dataset::format_det(rows);
  CHECK(text.find(",-1,-1,-1,1\n") != std::string::npos);
  CHECK(text.find(",-1,-1,-1,3\n") != std::string::npos);
  CHECK(text.find(",-1,-1,-1,-1\n") != std::string::npos);
  auto back = usvt::dataset::parse_det(text, "new.txt");
  REQUIRE(back);
  REQUIRE(back->rows.size() == 3);
  CHECK(back->rows[0].class_id == 0);
  CHECK(back->rows[1].class_id == 2);
  CHECK(back->rows[2].class_id == -1);

  usvt::dataset::ParseReport report;
  auto bad = usvt::dataset::parse_det("1,-1,1,2,3,4,0.5,-1,-1,-1,7\n1,-1,1,2,3,4,0.5,-1,-1,-1,x\n", "bad.txt",
                                      &report);
  REQUIRE(bad);
  CHECK(bad->rows.empty());
  CHECK(report.bad_rows() == 2);
}

TEST_CASE("the file detector publishes the det.txt class, the configured class without one", "[track][det]") {
  const fs::path path = fs::temp_directory_path() / "usvt_track_det_class.txt";
  {
    std::ofstream out(path);
    out << "1,-1,10,20,30,40,0.9,-1,-1,-1,3\n1,-1,100,20,30,40,0.8,-1,-1,-1,-1\n";
  }
  usvt::detect::DetectorConfig config;
  config.backend = usvt::detect::Backend::kFile;
  config.file.det_path = path.string();
  config.file.class_id = 1;
  auto detector = usvt::detect::make_detector(config);
  REQUIRE(detector);
  usvt::CameraFrame frame;
  frame.frame = 1;
  auto out = (*detector)->detect(frame);
  REQUIRE(out);
  REQUIRE(out->detections.size() == 2);
  CHECK(out->detections[0].class_id == 2);  // vessel from the file
  CHECK(out->detections[1].class_id == 1);  // configured class
}
