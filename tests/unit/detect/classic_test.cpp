// The classic (model-free) backend on synthetic water scenes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include <unistd.h>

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

// A ship straddling the horizon and a small boat on the water, 1920x1080, as frame 1.
usvt::CameraFrame ship_and_boat_frame() {
  const Hull ship{cv::Rect(600, 395, 180, 40), cv::Rect(640, 365, 80, 30)};
  const Hull boat{cv::Rect(1400, 700, 90, 30), cv::Rect()};
  return usvt::detect::test::jpeg_frame(usvt::detect::test::water_scene(1920, 1080, 400, {ship, boat}, 1), 1);
}

// Detections of one frame by the classic backend under two configurations.
std::pair<usvt::FrameDetections, usvt::FrameDetections> detect_under_both(
    const usvt::detect::DetectorConfig& first, const usvt::detect::DetectorConfig& second,
    const usvt::CameraFrame& frame) {
  auto a = usvt::detect::make_detector(first);
  auto b = usvt::detect::make_detector(second);
  REQUIRE(a.has_value());
  REQUIRE(b.has_value());
  auto from_a = (*a)->detect(frame);
  auto from_b = (*b)->detect(frame);
  REQUIRE(from_a.has_value());
  REQUIRE(from_b.has_value());
  return {std::move(*from_a), std::move(*from_b)};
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
  SECTION("truncated JPEG: refused before decoding, the reason named") {
    auto frame = usvt::detect::test::jpeg_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 80, 70)), 4);
    frame.data.resize(frame.data.size() / 2);
    auto result = (*detector)->detect(frame);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.status().code() == usvt::StatusCode::kParseError);
    CHECK_THAT(result.status().message(), Catch::Contains("EOI"));
    CHECK((*detector)->health().decode_failures == 1);
  }
  SECTION("JPEG whose header size differs from the frame's metadata") {
    auto frame = usvt::detect::test::jpeg_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 80, 70)), 5);
    frame.width_px = 1920;
    frame.height_px = 1080;
    auto result = (*detector)->detect(frame);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.status().code() == usvt::StatusCode::kInvalidArgument);
    CHECK_THAT(result.status().message(), Catch::Contains("64x48") && Catch::Contains("1920x1080"));
    CHECK((*detector)->health().bad_frames == 1);
    CHECK((*detector)->health().decode_failures == 0);
  }
  SECTION("JPEG header claiming a size over the limit (a decompression bomb)") {
    auto frame = usvt::detect::test::jpeg_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 80, 70)), 6);
    frame.width_px = 0;  // no metadata: only the header speaks
    frame.height_px = 0;
    bool patched = false;
    for (std::size_t i = 2; i + 8 < frame.data.size() && !patched; ++i) {
      if (frame.data[i] == 0xFF && frame.data[i + 1] == 0xC0) {  // SOF0: height at +5, width at +7
        frame.data[i + 5] = frame.data[i + 6] = frame.data[i + 7] = frame.data[i + 8] = 0xFF;
        patched = true;
      }
    }
    REQUIRE(patched);
    auto result = (*detector)->detect(frame);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.status().code() == usvt::StatusCode::kParseError);
    CHECK_THAT(result.status().message(), Catch::Contains("65535x65535"));
    CHECK((*detector)->health().decode_failures == 1);
  }
  SECTION("a PNG under the JPEG encoding decodes, as the offline images folder sends it") {
    usvt::CameraFrame frame;
    frame.sequence = "s";
    frame.frame = 7;
    frame.width_px = 64;
    frame.height_px = 48;
    REQUIRE(cv::imencode(".png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 80, 70)), frame.data));
    auto result = (*detector)->detect(frame);
    REQUIRE(result.has_value());
    CHECK((*detector)->health().frames_failed == 0);
  }
  SECTION("bytes that are neither JPEG nor PNG") {
    usvt::CameraFrame frame;
    frame.sequence = "s";
    frame.frame = 8;
    REQUIRE(cv::imencode(".bmp", cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 80, 70)), frame.data));
    auto result = (*detector)->detect(frame);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.status().code() == usvt::StatusCode::kParseError);
    CHECK_THAT(result.status().message(), Catch::Contains("s:8") && Catch::Contains("neither a JPEG"));
    CHECK((*detector)->health().decode_failures == 1);
  }
  SECTION("BGR8 frame over the size limit") {
    usvt::CameraFrame frame;
    frame.encoding = usvt::ImageEncoding::kBgr8;
    frame.width_px = 0xFFFFFFFFU;  // width * height * 3 would wrap around in 64 bits
    frame.height_px = 0xFFFFFFFFU;
    auto result = (*detector)->detect(frame);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.status().code() == usvt::StatusCode::kInvalidArgument);
    CHECK_THAT(result.status().message(), Catch::Contains("16384"));
    CHECK((*detector)->health().bad_frames == 1);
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

namespace {

// Adds a smooth bright glare ramp on the water: +`peak` grey levels at column `centre_x`, fading sideways and
// downwards, as a low sun makes.
void add_glare(cv::Mat& img, int horizon_y, int centre_x, double peak) {
  for (int y = horizon_y; y < img.rows; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    const double fade_y = std::exp(-static_cast<double>(y - horizon_y) / (0.6 * img.rows));
    for (int x = 0; x < img.cols; ++x) {
      const double dx = (x - centre_x) / (0.15 * img.cols);
      const double add = peak * fade_y * std::exp(-dx * dx);
      for (int c = 0; c < 3; ++c)
        row[x][c] = cv::saturate_cast<uchar>(row[x][c] + add);
    }
  }
}

}  // namespace

TEST_CASE("classic backend follows a smooth glare ramp on the water without false alarms",
          "[detect][classic]") {
  const Hull boat{cv::Rect(1200, 650, 120, 36), cv::Rect()};
  cv::Mat img = usvt::detect::test::water_scene(1920, 1080, 400, {}, 11);
  add_glare(img, 400, 900, 110.0);
  cv::rectangle(img, boat.hull, cv::Scalar(45, 45, 50), cv::FILLED);
  auto detector = usvt::detect::make_detector(classic_config());
  REQUIRE(detector.has_value());
  auto result = (*detector)->detect(usvt::detect::test::jpeg_frame(img, 1));
  REQUIRE(result.has_value());
  bool found = false;
  for (const auto& d : result->detections) {
    CAPTURE(d.box.left, d.box.top, d.box.width, d.box.height, d.score);
    const double iou = usvt::detect::box_iou(d.box, to_box(boat.hull));
    CHECK(iou > 0.1);  // nothing on the glare itself
    found = found || iou >= 0.5;
  }
  CHECK(found);
}

TEST_CASE("classic water does not climb a hull through its blurred edge", "[detect][classic]") {
  // A red hull whose edges are soft (as after the 1/4 decode of a rendered frame): each pixel of the edge is
  // a small step from the last, and only the water a few pixels back shows the hull is no ramp.
  cv::Mat img = usvt::detect::test::water_scene(1920, 1080, 400, {}, 14);
  const cv::Rect hull(800, 640, 240, 48);
  cv::rectangle(img, hull, cv::Scalar(60, 60, 150), cv::FILLED);
  const cv::Rect around(hull.x - 64, hull.y - 64, hull.width + 128, hull.height + 128);
  cv::GaussianBlur(img(around), img(around), cv::Size(0, 0), 8.0);
  auto neighbour_only = classic_config();
  neighbour_only.classic.water_step_baseline_frac = 0.0;
  const auto [with_baseline, without] =
      detect_under_both(classic_config(), neighbour_only, usvt::detect::test::jpeg_frame(img, 1));
  const auto best_iou = [&](const usvt::FrameDetections& found) {
    double best = 0.0;
    for (const auto& d : found.detections) {
      CAPTURE(d.box.left, d.box.top, d.box.width, d.box.height, d.score);
      best = std::max(best, usvt::detect::box_iou(d.box, to_box(hull)));
    }
    return best;
  };
  CHECK(best_iou(with_baseline) >= 0.5);
  CHECK(best_iou(without) < 0.5);  // the neighbour-only ramp floods it
}

TEST_CASE("classic boxes of hulls on the water end at their waterline", "[detect][classic]") {
  const Hull boat{cv::Rect(700, 720, 160, 40), cv::Rect(740, 690, 60, 30)};
  const cv::Mat img = usvt::detect::test::water_scene(1920, 1080, 380, {boat}, 12);
  auto detector = usvt::detect::make_detector(classic_config());
  REQUIRE(detector.has_value());
  auto result = (*detector)->detect(usvt::detect::test::jpeg_frame(img, 1));
  REQUIRE(result.has_value());
  REQUIRE_FALSE(result->detections.empty());
  const auto& best = result->detections.front();  // sorted by score
  CAPTURE(best.box.left, best.box.top, best.box.width, best.box.height);
  const double bottom = best.box.top + best.box.height;
  CHECK(std::abs(bottom - (boat.hull.y + boat.hull.height)) <= 8.0);  // 2 work pixels
  CHECK(usvt::detect::box_iou(best.box, to_box(boat.hull | boat.superstructure)) >= 0.5);
}

TEST_CASE("classic backend finds a boat moored in front of a bank", "[detect][classic]") {
  // A green bank band above the waterline, and a dark hull whose waterline dips below the bank's.
  cv::Mat img = usvt::detect::test::water_scene(1920, 1080, 420, {}, 13);
  cv::rectangle(img, cv::Rect(0, 380, 1920, 40), cv::Scalar(70, 120, 90), cv::FILLED);
  const cv::Rect hull(900, 390, 200, 48);
  cv::rectangle(img, hull, cv::Scalar(45, 45, 50), cv::FILLED);
  auto detector = usvt::detect::make_detector(classic_config());
  REQUIRE(detector.has_value());
  auto result = (*detector)->detect(usvt::detect::test::jpeg_frame(img, 1));
  REQUIRE(result.has_value());
  bool found = false;
  for (const auto& d : result->detections) {
    CAPTURE(d.box.left, d.box.top, d.box.width, d.box.height, d.score);
    found = found || usvt::detect::box_iou(d.box, to_box(hull)) >= 0.5;
  }
  CHECK(found);
}

TEST_CASE("classic backend finds a hull standing at the far bank's waterline by the shoreline band",
          "[detect][classic]") {
  // The hull's waterline is the bank's (no dip in the water top), so none of its pixels lie below the
  // shoreline; only its colour against the bank's edge along the shore shows it. A thin bright post on the
  // bank's edge (8 px, 2 px of the work image) is narrower than shore_band_min_run_px and stays unseen.
  cv::Mat img = usvt::detect::test::water_scene(1920, 1080, 420, {}, 16);
  cv::rectangle(img, cv::Rect(0, 380, 1920, 40), cv::Scalar(70, 120, 90), cv::FILLED);
  const cv::Rect hull(900, 388, 160, 32);  // 110 grey levels from the bank in red, 90 in green
  cv::rectangle(img, hull, cv::Scalar(30, 30, 200), cv::FILLED);
  const cv::Rect post(400, 396, 8, 24);
  cv::rectangle(img, post, cv::Scalar(240, 240, 240), cv::FILLED);
  auto without = classic_config();
  without.classic.shore_band_px = 0;
  const auto [with_band, no_band] =
      detect_under_both(classic_config(), without, usvt::detect::test::jpeg_frame(img, 1));
  const auto best_iou = [](const usvt::FrameDetections& found, const cv::Rect& r) {
    double best = 0.0;
    for (const auto& d : found.detections) {
      CAPTURE(d.box.left, d.box.top, d.box.width, d.box.height, d.score);
      best = std::max(best, usvt::detect::box_iou(d.box, to_box(r)));
    }
    return best;
  };
  CHECK(best_iou(with_band, hull) >= 0.5);
  CHECK(best_iou(no_band, hull) < 0.5);
  CHECK(best_iou(with_band, post) == 0.0);
}

TEST_CASE("classic hulls on the water keep their score under the waterline term", "[detect][classic]") {
  const auto frame = ship_and_boat_frame();
  auto plain = classic_config();
  plain.classic.dark_water_level = 0.0;
  plain.classic.waterline_weight = 0.0;
  auto weighted = plain;
  weighted.classic.waterline_weight = 1.0;  // a blob off the water would lose its whole evidence term
  const auto [a, b] = detect_under_both(plain, weighted, frame);
  REQUIRE(a.detections.size() >= 2);
  REQUIRE(a.detections.size() == b.detections.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    CHECK(b.detections[i].box.top == a.detections[i].box.top);
    CHECK(b.detections[i].score == Approx(a.detections[i].score).epsilon(1e-9));
  }
}

TEST_CASE("classic scores of blobs taller than wide scale with their aspect, boxes unchanged",
          "[detect][classic]") {
  // A wide hull and a tall dark post of the same colour on the water.
  const Hull wide{cv::Rect(500, 700, 160, 40), cv::Rect()};
  const Hull tall{cv::Rect(1300, 640, 32, 96), cv::Rect()};
  const auto frame =
      usvt::detect::test::jpeg_frame(usvt::detect::test::water_scene(1920, 1080, 400, {wide, tall}, 15), 1);
  auto plain = classic_config();
  plain.classic.min_aspect_for_full_score = 0.0;
  auto with_aspect = plain;
  with_aspect.classic.min_aspect_for_full_score = 1.5;
  const auto [a, b] = detect_under_both(plain, with_aspect, frame);
  REQUIRE(a.detections.size() == b.detections.size());
  const auto find = [](const usvt::FrameDetections& found, const cv::Rect& r) {
    for (const auto& d : found.detections)
      if (usvt::detect::box_iou(d.box, to_box(r)) >= 0.5) return d;
    FAIL("no box for the rectangle at x " << r.x);
    return usvt::Detection{};
  };
  const auto wide_a = find(a, wide.hull), wide_b = find(b, wide.hull);
  const auto tall_a = find(a, tall.hull), tall_b = find(b, tall.hull);
  CHECK(wide_b.score == Approx(wide_a.score).epsilon(1e-9));  // wider than 1.5: untouched
  CHECK(tall_b.box.left == tall_a.box.left);
  CHECK(tall_b.box.height == tall_a.box.height);
  // score = 0.1 + 0.9 x terms: the part above 0.1 scales by (width / height) / 1.5.
  const double factor = tall_a.box.width / tall_a.box.height / 1.5;
  CHECK(factor < 0.5);
  CHECK((tall_b.score - 0.1) == Approx(factor * (tall_a.score - 0.1)).epsilon(1e-6));
}

TEST_CASE("classic debug images show the water, the shoreline and the boxes, and never fail a frame",
          "[detect][classic]") {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("usvt_classic_debug_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto frame = ship_and_boat_frame();
  auto plain = classic_config();
  auto debug = plain;
  debug.classic.debug_dir = dir.string();
  const auto [a, b] = detect_under_both(plain, debug, frame);
  REQUIRE(a.detections.size() == b.detections.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i)
    CHECK(b.detections[i].score == a.detections[i].score);
  const cv::Mat vis = cv::imread((dir / "synthetic_000001.png").string(), cv::IMREAD_COLOR);
  REQUIRE_FALSE(vis.empty());
  CHECK(vis.cols == 480);  // the work image: 1920 / 4
  CHECK(vis.rows == 270);
  const auto count = [&](const cv::Vec3b& colour) {
    int n = 0;
    for (int y = 0; y < vis.rows; ++y)
      for (int x = 0; x < vis.cols; ++x)
        n += vis.at<cv::Vec3b>(y, x) == colour ? 1 : 0;
    return n;
  };
  CHECK(count(cv::Vec3b(0, 0, 255)) > 100);  // shoreline: about one pixel per column
  CHECK(count(cv::Vec3b(255, 0, 255)) > 0);  // box outlines
  // A folder that cannot be written: the frame is still detected, identically.
  auto unwritable = plain;
  unwritable.classic.debug_dir = (dir / "missing" / "deeper").string();
  const auto [c, d] = detect_under_both(plain, unwritable, frame);
  CHECK(d.detections.size() == c.detections.size());
  std::filesystem::remove_all(dir);
}

TEST_CASE("classic scores below the dark-water level drop by one common factor, boxes unchanged",
          "[detect][classic]") {
  const auto frame = ship_and_boat_frame();
  auto plain = classic_config();
  plain.classic.dark_water_level = 0.0;
  auto dimmed = plain;
  dimmed.classic.dark_water_level = 255.0;  // above the brightest channel of this scene's water
  const auto [a, b] = detect_under_both(plain, dimmed, frame);
  REQUIRE(!a.detections.empty());
  REQUIRE(a.detections.size() == b.detections.size());
  // score = 0.1 + 0.9 x terms: the part above 0.1 scales by min(1, brightness / level) < 1.
  const double factor = (b.detections[0].score - 0.1) / (a.detections[0].score - 0.1);
  CHECK(factor < 0.999);
  CHECK(factor > 0.0);
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    CHECK(b.detections[i].box.left == a.detections[i].box.left);
    CHECK((b.detections[i].score - 0.1) == Approx(factor * (a.detections[i].score - 0.1)).epsilon(1e-6));
  }
}
