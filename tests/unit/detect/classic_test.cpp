// The classic (model-free) backend on synthetic water scenes.
#include <catch2/catch.hpp>

#include "scene.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/detect/yolo_decode.hpp"

namespace {

using usvt::detect::test::Hull;

usvt::detect::DetectorConfig classic_config() {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = usvt::detect::Backend::kClassic;
  cfg.motion.enabled = false;
  return cfg;
}

usvt::BoxTlwh to_box(const cv::Rect& r) {
  return {double(r.x), double(r.y), double(r.width), double(r.height)};
}

}  // namespace

TEST_CASE("classic backend finds dark hulls on water and nothing else", "[detect][classic]") {
  // A ship straddling the horizon (hull below, white cabin above) and a small boat nearer the camera.
  const Hull ship{cv::Rect(600, 395, 180, 40), cv::Rect(640, 365, 80, 30)};
  const Hull boat{cv::Rect(1400, 700, 90, 30), cv::Rect()};
  const cv::Mat img = usvt::detect::test::water_scene(1920, 1080, 400, {ship, boat}, 1);
  auto detector = usvt::detect::make_detector(classic_config());
  REQUIRE(detector.has_value());
  auto result = (*detector)->detect(usvt::detect::test::jpeg_frame(img, 7));
  REQUIRE(result.has_value());
  CHECK(result->frame == 7);
  const usvt::BoxTlwh ship_box = to_box(ship.hull | ship.superstructure);
  const usvt::BoxTlwh boat_box = to_box(boat.hull);
  bool found_ship = false;
  bool found_boat = false;
  for (const auto& d : result->detections) {
    CAPTURE(d.box.left, d.box.top, d.box.width, d.box.height, d.score);
    const double iou_ship = usvt::detect::box_iou(d.box, ship_box);
    const double iou_boat = usvt::detect::box_iou(d.box, boat_box);
    found_ship = found_ship || iou_ship >= 0.5;
    found_boat = found_boat || iou_boat >= 0.5;
    CHECK(std::max(iou_ship, iou_boat) > 0.1);  // no false alarm away from the targets
    CHECK(d.score >= 0.1);
    CHECK(d.score <= 1.0);
    CHECK(d.class_id == 1);
  }
  CHECK(found_ship);
  CHECK(found_boat);
}

TEST_CASE("classic backend reports nothing on empty water", "[detect][classic]") {
  auto detector = usvt::detect::make_detector(classic_config());
  REQUIRE(detector.has_value());
  for (int seed : {2, 3, 4}) {
    const cv::Mat img = usvt::detect::test::water_scene(1920, 1080, 300 + 100 * seed, {}, seed);
    auto result = (*detector)->detect(usvt::detect::test::jpeg_frame(img, 1));
    REQUIRE(result.has_value());
    CHECK(result->detections.empty());
  }
}

TEST_CASE("classic backend survives black and tiny frames", "[detect][classic]") {
  auto detector = usvt::detect::make_detector(classic_config());
  REQUIRE(detector.has_value());
  SECTION("black 1920x1080") {
    auto result =
        (*detector)->detect(usvt::detect::test::bgr_frame(cv::Mat(1080, 1920, CV_8UC3, cv::Scalar(0)), 1));
    REQUIRE(result.has_value());
    CHECK(result->detections.empty());
  }
  SECTION("4x4 image") {
    auto result =
        (*detector)->detect(usvt::detect::test::bgr_frame(cv::Mat(4, 4, CV_8UC3, cv::Scalar(9)), 1));
    REQUIRE(result.has_value());
  }
}

TEST_CASE("bad frames are errors that are counted, not thrown", "[detect]") {
  auto detector = usvt::detect::make_detector(classic_config());
  REQUIRE(detector.has_value());
  SECTION("corrupt JPEG") {
    usvt::CameraFrame frame;
    frame.sequence = "s";
    frame.frame = 3;
    frame.data = {0xFF, 0xD8, 0x00, 0x01, 0x02};
    auto result = (*detector)->detect(frame);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.status().code() == usvt::StatusCode::kParseError);
    CHECK_THAT(result.status().message(), Catch::Contains("s:3"));
    CHECK((*detector)->health().decode_failures == 1);
  }
  SECTION("BGR8 with the wrong byte count") {
    usvt::CameraFrame frame;
    frame.encoding = usvt::ImageEncoding::kBgr8;
    frame.width_px = 10;
    frame.height_px = 10;
    frame.data.resize(299);
    auto result = (*detector)->detect(frame);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.status().code() == usvt::StatusCode::kInvalidArgument);
    CHECK((*detector)->health().bad_frames == 1);
    CHECK((*detector)->health().frames_failed == 1);
  }
}
