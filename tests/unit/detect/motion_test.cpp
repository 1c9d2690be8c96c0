// MotionEstimator: recovers a known image shift, falls back to invalid on featureless frames; the detector
// decoding ahead in detect_each() gives what detect() gives.
#include <catch2/catch.hpp>

#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/detect/motion.hpp"

namespace {

cv::Mat textured(int width, int height) {
  cv::Mat img(height, width, CV_8UC1, cv::Scalar(90));
  cv::RNG rng(11);
  for (int i = 0; i < 300; ++i) {
    const cv::Point p(rng.uniform(0, width), rng.uniform(0, height));
    cv::rectangle(img, p, p + cv::Point(rng.uniform(4, 30), rng.uniform(4, 30)),
                  cv::Scalar(rng.uniform(0, 255)), cv::FILLED);
  }
  return img;
}

cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

}  // namespace

TEST_CASE("motion estimator recovers a known translation in full-resolution pixels", "[detect][motion]") {
  usvt::detect::MotionEstimator estimator(usvt::detect::MotionConfig{});
  const cv::Mat a = textured(480, 270);
  const cv::Mat b = shifted(a, 3.0, -2.0);  // work image is 1/4 of full size: full shift (12, -8)
  const auto first = estimator.update(a.data, a.cols, a.rows, static_cast<int>(a.step[0]), 4.0);
  CHECK_FALSE(first.valid);
  const auto second = estimator.update(b.data, b.cols, b.rows, static_cast<int>(b.step[0]), 4.0);
  REQUIRE(second.valid);
  CHECK(second.affine[0] == Approx(1.0).margin(0.01));
  CHECK(second.affine[1] == Approx(0.0).margin(0.01));
  CHECK(second.affine[2] == Approx(12.0).margin(0.5));
  CHECK(second.affine[5] == Approx(-8.0).margin(0.5));
  CHECK(estimator.counters().valid == 1);
  CHECK(estimator.counters().invalid_first_frame == 1);
}

TEST_CASE("motion estimator falls back to invalid on black frames and counts it", "[detect][motion]") {
  usvt::detect::MotionEstimator estimator(usvt::detect::MotionConfig{});
  const cv::Mat black(270, 480, CV_8UC1, cv::Scalar(0));
  (void)estimator.update(black.data, black.cols, black.rows, static_cast<int>(black.step[0]), 1.0);
  const auto m = estimator.update(black.data, black.cols, black.rows, static_cast<int>(black.step[0]), 1.0);
  CHECK_FALSE(m.valid);
  CHECK(m.affine[0] == 1.0);
  CHECK(m.affine[2] == 0.0);
  CHECK(estimator.counters().invalid_featureless == 1);
  SECTION("null or empty input is invalid too") {
    CHECK_FALSE(estimator.update(nullptr, 10, 10, 10, 1.0).valid);
    CHECK_FALSE(estimator.update(black.data, 0, 0, 0, 1.0).valid);
  }
}

TEST_CASE("detector publishes the global motion of a panning camera", "[detect][motion]") {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = usvt::detect::Backend::kClassic;
  cfg.motion.enabled = true;
  auto detector = usvt::detect::make_detector(cfg);
  REQUIRE(detector.has_value());
  cv::Mat grey = textured(1920, 1080);
  cv::Mat a;
  cv::cvtColor(grey, a, cv::COLOR_GRAY2BGR);
  const cv::Mat b = shifted(a, -16.0, 8.0);
  auto first = (*detector)->detect(usvt::detect::test::jpeg_frame(a, 1));
  auto second = (*detector)->detect(usvt::detect::test::jpeg_frame(b, 2));
  REQUIRE(first.has_value());
  REQUIRE(second.has_value());
  CHECK_FALSE(first->motion.valid);
  REQUIRE(second->motion.valid);
  CHECK(second->motion.affine[2] == Approx(-16.0).margin(1.5));
  CHECK(second->motion.affine[5] == Approx(8.0).margin(1.5));
  CHECK((*detector)->health().motion_valid == 1);
  CHECK((*detector)->health().motion_invalid == 1);
}

namespace {

// Six frames of a camera panning over a textured scene, the fourth one truncated (undecodable).
std::vector<usvt::CameraFrame> panning_frames() {
  cv::Mat grey = textured(960, 540);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  std::vector<usvt::CameraFrame> frames;
  for (std::uint32_t i = 0; i < 6; ++i)
    frames.push_back(usvt::detect::test::jpeg_frame(shifted(bgr, -4.0 * i, 2.0 * i), i + 1));
  frames[3].data.resize(frames[3].data.size() / 2);
  return frames;
}

void check_batch_equals_single(usvt::detect::DetectorConfig cfg) {
  cfg.motion.enabled = true;
  auto single = usvt::detect::make_detector(cfg);
  auto batched = usvt::detect::make_detector(cfg);
  REQUIRE(single.has_value());
  REQUIRE(batched.has_value());
  const auto frames = panning_frames();
  std::vector<std::size_t> order;
  (*batched)->detect_each(frames, [&](std::size_t i, usvt::Expected<usvt::FrameDetections> got) {
    order.push_back(i);
    auto want = (*single)->detect(frames[i]);
    REQUIRE(got.has_value() == want.has_value());
    if (!want) {
      CHECK(got.status().to_string() == want.status().to_string());
      return;
    }
    CHECK(got->frame == want->frame);
    CHECK(got->detections.size() == want->detections.size());
    CHECK(got->motion.valid == want->motion.valid);
    CHECK(got->motion.affine == want->motion.affine);  // bit for bit: the same pixels, the same estimate
  });
  CHECK(order == std::vector<std::size_t>{0, 1, 2, 3, 4, 5});
  const auto a = (*single)->health();
  const auto b = (*batched)->health();
  CHECK(b.frames_in == a.frames_in);
  CHECK(b.frames_ok == a.frames_ok);
  CHECK(b.frames_failed == a.frames_failed);
  CHECK(b.decode_failures == a.decode_failures);
  CHECK(b.motion_valid == a.motion_valid);
  CHECK(b.motion_invalid == a.motion_invalid);
  CHECK(a.motion_valid >= 3);  // frames 2, 3 and 6 (5 follows the bad frame)
}

}  // namespace

TEST_CASE("detect_each decoding ahead equals detect frame by frame, a bad frame included",
          "[detect][motion]"){
    SECTION("classic backend: colour pixels, a bad frame fails"){usvt::detect::DetectorConfig cfg;
cfg.backend = usvt::detect::Backend::kClassic;
check_batch_equals_single(cfg);
}
#ifdef USVT_TEST_FILE_BACKEND
SECTION("file backend: grey pixels for the motion estimate only, a bad frame still succeeds") {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = usvt::detect::Backend::kFile;
  cfg.file.det_path = std::string(USVT_BINARY_DIR) + "/detect_each_det.txt";
  std::ofstream(cfg.file.det_path) << "2,-1,10,20,30,40,0.9,-1,-1,-1\n5,-1,12,20,30,40,0.8,-1,-1,-1\n";
  check_batch_equals_single(cfg);
}
#endif
}

#ifdef USVT_TEST_FILE_BACKEND
TEST_CASE("grey decode for the motion estimate gives the luma of the colour decode within a grey level",
          "[detect][motion]") {
  // The file backend's motion-only path decodes grey; the estimate must match the colour path's closely.
  usvt::detect::DetectorConfig colour_cfg;
  colour_cfg.backend = usvt::detect::Backend::kClassic;
  colour_cfg.motion.enabled = true;
  usvt::detect::DetectorConfig grey_cfg = colour_cfg;
  grey_cfg.backend = usvt::detect::Backend::kFile;
  grey_cfg.file.det_path = std::string(USVT_BINARY_DIR) + "/detect_grey_det.txt";
  std::ofstream(grey_cfg.file.det_path) << "1,-1,10,20,30,40,0.9,-1,-1,-1\n";
  auto colour = usvt::detect::make_detector(colour_cfg);
  auto grey = usvt::detect::make_detector(grey_cfg);
  REQUIRE(colour.has_value());
  REQUIRE(grey.has_value());
  const auto frames = panning_frames();
  for (std::size_t i = 0; i < 3; ++i) {
    auto c = (*colour)->detect(frames[i]);
    auto g = (*grey)->detect(frames[i]);
    REQUIRE(c.has_value());
    REQUIRE(g.has_value());
    REQUIRE(c->motion.valid == g->motion.valid);
    if (!c->motion.valid) continue;
    CHECK(g->motion.affine[2] == Approx(c->motion.affine[2]).margin(0.05));  // [full px]
    CHECK(g->motion.affine[5] == Approx(c->motion.affine[5]).margin(0.05));
    CHECK(g->motion.affine[2] == Approx(-4.0).margin(0.5));
  }
}
#endif
