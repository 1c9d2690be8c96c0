// MotionEstimator: recovers a known image shift, falls back to invalid on featureless frames.
#include <catch2/catch.hpp>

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
