// The random-weight YOLOv8n-architecture network of make_yolov8n_model.py (generated at 320x320 into the
// build dir with its numpy reference output): OpenCV DNN computes the same graph, and the onnx backend
// decodes it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

#include "usvt/detect/detector.hpp"
#include "usvt/detect/yolo_decode.hpp"

namespace {

constexpr int kSize = 320;
constexpr int kAnchors = 40 * 40 + 20 * 20 + 10 * 10;
constexpr int kAttributes = 4 + 80;

std::string model_file(const std::string& name) {
  return std::string(USVT_DETECT_MODEL_DIR) + "/" + name;
}

std::vector<float> read_floats(const std::string& path, std::size_t count) {
  std::vector<float> values(count);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(count * sizeof(float)));
  REQUIRE(in.gcount() == static_cast<std::streamsize>(count * sizeof(float)));
  return values;
}

// The calibration image (NCHW RGB in [0, 1]) as the 8-bit BGR frame it came from, rounded to grey levels.
usvt::CameraFrame calibration_frame(const std::vector<float>& nchw) {
  usvt::CameraFrame frame;
  frame.sequence = "yolov8n";
  frame.frame = 1;
  frame.encoding = usvt::ImageEncoding::kBgr8;
  frame.width_px = kSize;
  frame.height_px = kSize;
  frame.data.resize(static_cast<std::size_t>(kSize) * kSize * 3);
  const std::size_t plane = static_cast<std::size_t>(kSize) * kSize;
  for (std::size_t i = 0; i < plane; ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      const float v = std::round(nchw[c * plane + i] * 255.0f);
      frame.data[3 * i + (2 - c)] = static_cast<std::uint8_t>(std::clamp(v, 0.0f, 255.0f));
    }
  }
  return frame;
}

}  // namespace

TEST_CASE("OpenCV DNN computes the YOLOv8n-architecture graph as the numpy reference does",
          "[detect][onnx]") {
  cv::dnn::Net net = cv::dnn::readNetFromONNX(model_file("yolov8n_random_320.onnx"));
  REQUIRE_FALSE(net.empty());
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const std::string reference = model_file("yolov8n_random_320.f32");
  std::vector<float> input = read_floats(reference + ".input", 3 * kSize * kSize);
  const int input_shape[4] = {1, 3, kSize, kSize};
  net.setInput(cv::Mat(4, input_shape, CV_32F, input.data()));
  const cv::Mat output = net.forward();
  REQUIRE(output.dims == 3);
  CHECK(output.size[0] == 1);
  CHECK(output.size[1] == kAttributes);
  CHECK(output.size[2] == kAnchors);
  const std::vector<float> expected =
      read_floats(reference, static_cast<std::size_t>(kAttributes) * kAnchors);
  const float* got = output.ptr<float>();
  // An OpenCV that computes Sub(anchors, lt) as lt - anchors
  // (usvt::detect::opencv_onnx_sub_constant_first_ok) gives centre' = (lt + rb) / 2 * stride = wh / 2 and wh'
  // = (2 anchors + rb - lt) * stride = 2 centre: the box rows are checked against that known result there,
  // every other operator of the graph as everywhere.
  const bool sub_ok = usvt::detect::opencv_onnx_sub_constant_first_ok();
#if CV_VERSION_MAJOR > 4 || (CV_VERSION_MAJOR == 4 && CV_VERSION_MINOR >= 6)
  CHECK(sub_ok);  // the probe itself: no false alarm where OpenCV is known to be right
#endif
  if (!sub_ok) {
    WARN("OpenCV " CV_VERSION
         " computes ONNX Sub(constant, x) as x - constant (OpenCV issue 20852): YOLOv8 "
         "boxes from it are wrong; the box rows are compared with that known result");
  }
  const auto reference_at = [&](std::size_t i) -> double {
    const std::size_t anchors = static_cast<std::size_t>(kAnchors);
    if (sub_ok || i >= 4 * anchors) return expected[i];
    const std::size_t row = i / anchors, a = i % anchors;
    return row < 2 ? expected[(row + 2) * anchors + a] / 2.0 : 2.0 * expected[(row - 2) * anchors + a];
  };
  double worst = 0.0;
  int above_threshold = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const double want = reference_at(i);
    worst = std::max(worst, std::abs(static_cast<double>(got[i]) - want) / (1.0 + std::abs(want)));
    if (i >= static_cast<std::size_t>(4) * kAnchors && expected[i] > 0.1f) ++above_threshold;
  }
  // Float rounding through 64 convolutions; a wrong operator or layout would differ by order one.
  CHECK(worst < 2e-3);
  CHECK(above_threshold > 0);  // the network is not degenerate: some class scores pass the low threshold
}

TEST_CASE("onnx backend decodes the YOLOv8n-architecture output as the public decode functions do",
          "[detect][onnx]") {
  usvt::detect::DetectorConfig cfg;
  cfg.backend = usvt::detect::Backend::kOnnx;
  cfg.onnx.model_path = model_file("yolov8n_random_320.onnx");
  cfg.onnx.input_width = kSize;
  cfg.onnx.input_height = kSize;
  cfg.onnx.class_map.assign(80, 1);  // every model class -> boat
  cfg.motion.enabled = false;
  auto detector = usvt::detect::make_detector(cfg);
  REQUIRE(detector);
  const std::vector<float> input = read_floats(model_file("yolov8n_random_320.f32.input"), 3 * kSize * kSize);
  const usvt::CameraFrame frame = calibration_frame(input);
  auto result = (*detector)->detect(frame);
  REQUIRE(result);

  // Same frame through OpenCV DNN directly (frame size = input size, so the letterbox is the identity).
  cv::dnn::Net net = cv::dnn::readNetFromONNX(cfg.onnx.model_path);
  const int input_shape[4] = {1, 3, kSize, kSize};
  cv::Mat blob(4, input_shape, CV_32F);
  const std::size_t plane = static_cast<std::size_t>(kSize) * kSize;
  for (std::size_t i = 0; i < plane; ++i) {
    for (std::size_t c = 0; c < 3; ++c)
      blob.ptr<float>()[c * plane + i] =
          static_cast<float>(frame.data[3 * i + (2 - c)]) * static_cast<float>(cfg.onnx.scale) + 0.0f;
  }
  net.setInput(blob);
  const cv::Mat output = net.forward();
  auto layout = usvt::detect::decide_layout({1, kAttributes, kAnchors}, usvt::detect::YoloLayout::kAuto, 80);
  REQUIRE(layout);
  CHECK(layout->layout == usvt::detect::YoloLayout::kV8);
  usvt::detect::DecodeParams params;
  params.class_map = cfg.onnx.class_map;
  auto expected = usvt::detect::nms_class_aware(
      usvt::detect::decode_yolo(output.ptr<float>(), *layout, params), cfg.onnx.nms_iou, cfg.max_detections);
  const usvt::detect::Letterbox identity = usvt::detect::make_letterbox(kSize, kSize, kSize, kSize);
  for (auto& d : expected)
    d.box = usvt::detect::unletterbox(d.box, identity, kSize, kSize);

  const auto& got = result->detections;
  REQUIRE(!expected.empty());
  REQUIRE(got.size() == expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    CHECK(got[i].score >= 0.1);
    CHECK(got[i].class_id == 1);
    CHECK(got[i].score == Approx(expected[i].score).margin(1e-4));
    CHECK(got[i].box.left == Approx(expected[i].box.left).margin(1e-2));
    CHECK(got[i].box.top == Approx(expected[i].box.top).margin(1e-2));
    CHECK(got[i].box.width == Approx(expected[i].box.width).margin(1e-2));
    CHECK(got[i].box.height == Approx(expected[i].box.height).margin(1e-2));
    if (i > 0) CHECK(got[i].score <= got[i - 1].score);
  }
}
