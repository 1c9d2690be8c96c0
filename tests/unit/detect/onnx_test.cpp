// The onnx backend on the tiny models of make_test_models.py (generated into the build dir at build time).
#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <string>

#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>

#include "usvt/detect/detector.hpp"

namespace {

using usvt::CameraFrame;
using usvt::Detection;
using usvt::ImageEncoding;
using usvt::detect::Backend;
using usvt::detect::DetectorConfig;
using usvt::detect::make_detector;

std::string model(const std::string& name) {
  return std::string(USVT_DETECT_MODEL_DIR) + "/" + name;
}

DetectorConfig tiny_config(const std::string& name) {
  DetectorConfig cfg;
  cfg.backend = Backend::kOnnx;
  cfg.onnx.model_path = model(name);
  cfg.onnx.input_width = 64;
  cfg.onnx.input_height = 64;
  cfg.onnx.class_map = {0, 1, 2, -1};  // ship, boat, vessel, ignore
  cfg.motion.enabled = false;
  return cfg;
}

CameraFrame solid_frame(int width, int height, std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  CameraFrame frame;
  frame.sequence = "seq";
  frame.frame = 5;
  frame.stamp_ns = 123456789;
  frame.encoding = ImageEncoding::kBgr8;
  frame.width_px = static_cast<std::uint32_t>(width);
  frame.height_px = static_cast<std::uint32_t>(height);
  frame.data.resize(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < frame.data.size(); i += 3) {
    frame.data[i] = b;
    frame.data[i + 1] = g;
    frame.data[i + 2] = r;
  }
  return frame;
}

void check_box(const Detection& d, double left, double top, double width, double height, int class_id,
               double score) {
  CHECK(d.box.left == Approx(left).margin(1e-4));
  CHECK(d.box.top == Approx(top).margin(1e-4));
  CHECK(d.box.width == Approx(width).margin(1e-4));
  CHECK(d.box.height == Approx(height).margin(1e-4));
  CHECK(d.class_id == class_id);
  CHECK(d.score == Approx(score).margin(1e-5));
}

}  // namespace

TEST_CASE("onnx backend decodes both layouts to the same un-letterboxed, NMS-filtered boxes",
          "[detect][onnx]") {
  const std::string name = GENERATE(std::string("tiny_v8.onnx"), std::string("tiny_v5.onnx"));
  CAPTURE(name);
  auto detector = make_detector(tiny_config(name));
  REQUIRE(detector.status().message() == "");
  // 128x96 black image: letterbox scale 0.5 -> 64x48 placed 8 px down; boxes map back by x2 after -8 in y.
  auto result = (*detector)->detect(solid_frame(128, 96, 0, 0, 0));
  REQUIRE(result.has_value());
  CHECK(result->sequence == "seq");
  CHECK(result->frame == 5);
  CHECK(result->stamp_ns == 123456789);
  const auto& dets = result->detections;
  REQUIRE(dets.size() == 3);
  check_box(dets[0], 48, 40, 32, 16, 0, 0.9);   // box 0: ship
  check_box(dets[1], 50, 40, 32, 16, 1, 0.7);   // box 2: boat, overlaps box 0 but another class
  check_box(dets[2], 90, 18, 20, 12, 2, 0.15);  // box 4: low score kept
  // Box 1 (suppressed by NMS), box 3 (0.05), box 5 (ignored class) and box 6 (0.5 x pad mean 0.056) are
  // absent.
  CHECK((*detector)->health().frames_ok == 1);
  CHECK((*detector)->health().detections_out == 3);
}

TEST_CASE("onnx backend raises the low threshold and the NMS IoU from config", "[detect][onnx]") {
  SECTION("score threshold 0.5 keeps only the ship and the boat") {
    auto cfg = tiny_config("tiny_v8.onnx");
    cfg.score_threshold = 0.5;
    auto detector = make_detector(cfg);
    REQUIRE(detector.has_value());
    auto result = (*detector)->detect(solid_frame(128, 96, 0, 0, 0));
    REQUIRE(result.has_value());
    REQUIRE(result->detections.size() == 2);
    CHECK(result->detections[1].score == Approx(0.7));
  }
  SECTION("NMS IoU 0.95 keeps the overlapping same-class box") {
    auto cfg = tiny_config("tiny_v8.onnx");
    cfg.onnx.nms_iou = 0.95;
    auto detector = make_detector(cfg);
    REQUIRE(detector.has_value());
    auto result = (*detector)->detect(solid_frame(128, 96, 0, 0, 0));
    REQUIRE(result.has_value());
    REQUIRE(result->detections.size() == 4);
    check_box(result->detections[1], 50, 40, 32, 16, 0, 0.8);
  }
}

TEST_CASE("onnx backend feeds channels in the configured order and normalisation", "[detect][onnx]") {
  // A pure red 64x64 image needs no letterbox; box 6 scores 0.5 x (network channel 0).
  const CameraFrame red = solid_frame(64, 64, 0, 0, 255);
  auto find_box6 = [](const std::vector<Detection>& dets) -> const Detection* {
    for (const auto& d : dets) {
      if (d.box.left == Approx(9.0) && d.box.top == Approx(9.0)) return &d;
    }
    return nullptr;
  };
  SECTION("rgb: channel 0 is red = 1.0") {
    auto detector = make_detector(tiny_config("tiny_v8.onnx"));
    REQUIRE(detector.has_value());
    auto result = (*detector)->detect(red);
    REQUIRE(result.has_value());
    const Detection* d = find_box6(result->detections);
    REQUIRE(d != nullptr);
    check_box(*d, 9, 9, 6, 6, 2, 0.5);
  }
  SECTION("bgr: channel 0 is blue = 0") {
    auto cfg = tiny_config("tiny_v8.onnx");
    cfg.onnx.swap_rb = false;
    auto detector = make_detector(cfg);
    REQUIRE(detector.has_value());
    auto result = (*detector)->detect(red);
    REQUIRE(result.has_value());
    CHECK(find_box6(result->detections) == nullptr);
  }
  SECTION("mean 0.5, std 2 on channel 0 gives (1 - 0.5) / 2 = 0.25, score 0.125") {
    auto cfg = tiny_config("tiny_v5.onnx");
    cfg.onnx.mean = {0.5, 0.0, 0.0};
    cfg.onnx.std_dev = {2.0, 1.0, 1.0};
    auto detector = make_detector(cfg);
    REQUIRE(detector.has_value());
    auto result = (*detector)->detect(red);
    REQUIRE(result.has_value());
    const Detection* d = find_box6(result->detections);
    REQUIRE(d != nullptr);
    CHECK(d->score == Approx(0.125).margin(1e-5));
  }
}

TEST_CASE("onnx backend accepts JPEG frames", "[detect][onnx]") {
  // A black 128x96 JPEG decodes to the same boxes as the BGR8 frame.
  auto detector = make_detector(tiny_config("tiny_v8.onnx"));
  REQUIRE(detector.has_value());
  CameraFrame frame;
  frame.encoding = ImageEncoding::kJpeg;
  frame.width_px = 128;
  frame.height_px = 96;
  REQUIRE(cv::imencode(".jpg", cv::Mat(96, 128, CV_8UC3, cv::Scalar::all(0)), frame.data));
  auto result = (*detector)->detect(frame);
  REQUIRE(result.has_value());
  REQUIRE(result->detections.size() == 3);
  check_box(result->detections[0], 48, 40, 32, 16, 0, 0.9);
}

TEST_CASE("onnx backend start-up errors name the file and the shapes", "[detect][onnx]") {
  SECTION("missing model") {
    auto cfg = tiny_config("does_not_exist.onnx");
    auto detector = make_detector(cfg);
    REQUIRE_FALSE(detector.has_value());
    CHECK(detector.status().code() == usvt::StatusCode::kNotFound);
    CHECK_THAT(detector.status().message(), Catch::Contains("does_not_exist.onnx"));
  }
  SECTION("corrupt model") {
    const std::string path = std::string(USVT_DETECT_MODEL_DIR) + "/corrupt.onnx";
    {
      std::ofstream out(path, std::ios::binary);
      out << "this is not a protobuf \x01\x02\x03 model";
    }
    auto cfg = tiny_config("corrupt.onnx");
    auto detector = make_detector(cfg);
    REQUIRE_FALSE(detector.has_value());
    CHECK(detector.status().code() == usvt::StatusCode::kParseError);
    CHECK_THAT(detector.status().message(), Catch::Contains("corrupt.onnx"));
  }
  SECTION("output shape that is no YOLO layout") {
    auto detector = make_detector(tiny_config("bad_shape.onnx"));
    REQUIRE_FALSE(detector.has_value());
    CHECK(detector.status().code() == usvt::StatusCode::kParseError);
    CHECK_THAT(detector.status().message(), Catch::Contains("bad_shape.onnx"));
    CHECK_THAT(detector.status().message(), Catch::Contains("[1, 2, 3]"));
    CHECK_THAT(detector.status().message(), Catch::Contains("[1, 3, 64, 64]"));
  }
}

TEST_CASE("a CUDA device that this OpenCV cannot run is a start-up error naming the key", "[detect][onnx]") {
  DetectorConfig cfg = tiny_config("tiny_v8.onnx");
  cfg.onnx.device = usvt::detect::DnnDevice::kCudaFp16;
  const auto targets = cv::dnn::getAvailableTargets(cv::dnn::DNN_BACKEND_CUDA);
  const bool has_fp16 =
      std::find(targets.begin(), targets.end(), cv::dnn::DNN_TARGET_CUDA_FP16) != targets.end();
  auto detector = make_detector(cfg);
  if (has_fp16) {
    CHECK(detector.has_value());  // an OpenCV built with CUDA runs it
  } else {
    REQUIRE_FALSE(detector.has_value());
    CHECK(detector.status().code() == usvt::StatusCode::kUnsupported);
    CHECK_THAT(detector.status().message(),
               Catch::Contains("onnx.device cuda_fp16") && Catch::Contains("CUDA"));
  }
}

TEST_CASE("layout nanodet on a single-output model is a start-up error naming onnx.outputs",
          "[detect][onnx]") {
  DetectorConfig cfg = tiny_config("tiny_v8.onnx");
  cfg.onnx.layout = usvt::detect::YoloLayout::kNanodet;
  auto detector = make_detector(cfg);
  REQUIRE_FALSE(detector.has_value());
  CHECK(detector.status().code() == usvt::StatusCode::kParseError);
  CHECK_THAT(detector.status().message(), Catch::Contains("onnx.outputs"));
}

namespace {

// tiny_nanodet.onnx of make_test_models.py: strides 8 and 16 at 32x32, 2 classes, reg_max 1.
DetectorConfig tiny_nanodet_config() {
  DetectorConfig cfg;
  cfg.backend = Backend::kOnnx;
  cfg.onnx.model_path = model("tiny_nanodet.onnx");
  cfg.onnx.input_width = 32;
  cfg.onnx.input_height = 32;
  cfg.onnx.letterbox = usvt::detect::LetterboxMode::kCenterWarp;
  cfg.onnx.strides = {8, 16};
  cfg.onnx.reg_max = 1;
  cfg.onnx.output_names = {"cls_8", "dis_8", "cls_16", "dis_16"};
  cfg.onnx.class_map = {2, 1};  // model class 0 -> vessel, 1 -> boat
  cfg.motion.enabled = false;
  return cfg;
}

}  // namespace

TEST_CASE("the onnx backend decodes a nanodet model found by its outputs and maps boxes through the warp",
          "[detect][onnx][nanodet]") {
  // A 64x32 frame decodes at 1/2 (32x16) and is warped into 32x32 with 8 px of border above and below.
  auto detector = make_detector(tiny_nanodet_config());
  REQUIRE(detector.has_value());
  CHECK_THAT((*detector)->describe(), Catch::Contains("nanodet outputs"));
  auto dets = (*detector)->detect(solid_frame(64, 32, 90, 90, 90));
  REQUIRE(dets.has_value());
  REQUIRE(dets->detections.size() == 2);
  // Stride 8: input box (4, 4)-(20, 20) -> full-size (8, 0)-(40, 24), its top clipped to the image.
  check_box(dets->detections[0], 8.0, 0.0, 32.0, 24.0, 1, 0.9);
  // Stride 16: input box (8, 8)-(24, 24) -> full-size (16, 0)-(48, 32).
  check_box(dets->detections[1], 16.0, 0.0, 32.0, 32.0, 2, 0.6);

  SECTION("raw classes publish the model's own class index") {
    DetectorConfig cfg = tiny_nanodet_config();
    cfg.onnx.raw_classes = true;
    auto raw = make_detector(cfg);
    REQUIRE(raw.has_value());
    auto raw_dets = (*raw)->detect(solid_frame(64, 32, 90, 90, 90));
    REQUIRE(raw_dets.has_value());
    REQUIRE(raw_dets->detections.size() == 2);
    CHECK(raw_dets->detections[0].class_id == 1);
    CHECK(raw_dets->detections[1].class_id == 0);
  }
}

TEST_CASE("a nanodet model with a missing output name or another reg_max is a start-up error naming it",
          "[detect][onnx][nanodet]") {
  DetectorConfig cfg = tiny_nanodet_config();
  cfg.onnx.output_names = {"cls_8", "dis_8", "cls_16", "no_such_output"};
  auto missing = make_detector(cfg);
  REQUIRE_FALSE(missing.has_value());
  CHECK_THAT(missing.status().message(), Catch::Contains("onnx.outputs"));

  cfg = tiny_nanodet_config();
  cfg.onnx.reg_max = 2;
  auto wrong = make_detector(cfg);
  REQUIRE_FALSE(wrong.has_value());
  CHECK(wrong.status().code() == usvt::StatusCode::kParseError);
  CHECK_THAT(wrong.status().message(), Catch::Contains("dis_8") && Catch::Contains("reg_max 2"));
}
