// The file backend: public detections from a MOT det.txt, per frame.
#include <catch2/catch.hpp>

#include <fstream>
#include <string>

#include "usvt/detect/detector.hpp"

namespace {

std::string write_det(const std::string& name, const std::string& text) {
  const std::string path = std::string(USVT_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

usvt::CameraFrame frame_number(std::uint32_t index) {
  usvt::CameraFrame frame;
  frame.sequence = "seq01";
  frame.frame = index;
  frame.stamp_ns = 1000 + index;
  return frame;  // no pixels: the file backend does not decode
}

}  // namespace

TEST_CASE("file backend publishes each frame's det.txt rows for that frame only", "[detect][file]") {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = usvt::detect::Backend::kFile;
  cfg.motion.enabled = false;
  cfg.score_threshold = 0.0;
  cfg.file.det_path = write_det("detect_file_test_det.txt",
                                "1,-1,10,20,30,40,0.9,-1,-1,-1\n"
                                "3,-1,100,200,50,60,0.4,-1,-1,-1\n"
                                "1,-1,11,21,31,41,0.6,-1,-1,-1\n"
                                "3,-1,1,2,3,4,0.8,-1,-1,-1\n"
                                "3,-1,not,a,row\n");
  auto detector = usvt::detect::make_detector(cfg);
  REQUIRE(detector.status().message() == "");
  auto f1 = (*detector)->detect(frame_number(1));
  auto f2 = (*detector)->detect(frame_number(2));
  auto f3 = (*detector)->detect(frame_number(3));
  auto f4 = (*detector)->detect(frame_number(4));
  REQUIRE(f1.has_value());
  REQUIRE(f2.has_value());
  REQUIRE(f3.has_value());
  REQUIRE(f4.has_value());
  REQUIRE(f1->detections.size() == 2);
  CHECK(f1->detections[0].box.left == 10.0);
  CHECK(f1->detections[0].box.height == 40.0);
  CHECK(f1->detections[0].score == 0.9);
  CHECK(f1->detections[0].class_id == 1);  // default class: boat
  CHECK(f1->detections[1].score == 0.6);
  CHECK(f1->stamp_ns == 1001);
  CHECK(f2->detections.empty());
  REQUIRE(f3->detections.size() == 2);
  CHECK(f3->detections[0].score == 0.8);  // sorted by score
  CHECK(f3->detections[1].box.top == 200.0);
  CHECK(f4->detections.empty());
  CHECK((*detector)->health().detections_out == 4);
  SECTION("the low threshold applies to file detections too") {
    auto cfg_low = cfg;
    cfg_low.score_threshold = 0.5;
    auto filtered = usvt::detect::make_detector(cfg_low);
    REQUIRE(filtered.has_value());
    auto r = (*filtered)->detect(frame_number(3));
    REQUIRE(r.has_value());
    CHECK(r->detections.size() == 1);
  }
}

TEST_CASE("file backend with motion still publishes rows when the pixels are bad", "[detect][file]") {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = usvt::detect::Backend::kFile;
  cfg.motion.enabled = true;
  cfg.file.det_path = write_det("detect_file_motion_det.txt", "2,-1,10,20,30,40,0.9,-1,-1,-1\n");
  auto detector = usvt::detect::make_detector(cfg);
  REQUIRE(detector.has_value());
  auto result = (*detector)->detect(frame_number(2));  // JPEG encoding, no bytes
  REQUIRE(result.has_value());
  CHECK(result->detections.size() == 1);
  CHECK_FALSE(result->motion.valid);
  CHECK((*detector)->health().decode_failures == 1);
  CHECK((*detector)->health().frames_failed == 0);
  CHECK((*detector)->health().motion_invalid == 1);
}

TEST_CASE("file backend start-up error names the missing det file", "[detect][file]") {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = usvt::detect::Backend::kFile;
  cfg.file.det_path = std::string(USVT_BINARY_DIR) + "/no_such_dir/det.txt";
  auto detector = usvt::detect::make_detector(cfg);
  REQUIRE_FALSE(detector.has_value());
  CHECK(detector.status().code() == usvt::StatusCode::kNotFound);
  CHECK_THAT(detector.status().message(), Catch::Contains("no_such_dir/det.txt"));
}
