// load_detect_config: values, defaults and errors naming their keys.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "usvt/detect/config.hpp"

TEST_CASE("detect config reads every backend's keys", "[detect][config]") {
  auto reader = usvt::config::ConfigReader::from_string(R"(
detect:
  backend: onnx
  score_threshold: 0.2
  onnx:
    model: m.onnx
    input_width: 320
    input_height: 256
    channel_order: bgr
    layout: v5
    nms_iou: 0.6
    class_map: [boat, ignore, ship]
  classic:
    deviation_threshold: 5
    waterline_weight: 0.5
    dark_water_level: 60
    class: vessel
  motion:
    enabled: false
)");
  REQUIRE(reader.has_value());
  auto cfg = usvt::detect::load_detect_config(*reader, "detect");
  REQUIRE(cfg.has_value());
  REQUIRE(reader->finish().is_ok());
  CHECK(cfg->backend == usvt::detect::Backend::kOnnx);
  CHECK(cfg->score_threshold == 0.2);
  CHECK(cfg->onnx.model_path == "m.onnx");
  CHECK(cfg->onnx.input_width == 320);
  CHECK(cfg->onnx.input_height == 256);
  CHECK_FALSE(cfg->onnx.swap_rb);
  CHECK(cfg->onnx.layout == usvt::detect::YoloLayout::kV5);
  CHECK(cfg->onnx.nms_iou == 0.6);
  CHECK(cfg->onnx.class_map == std::vector<int>{1, -1, 0});
  CHECK(cfg->classic.deviation_threshold == 5.0);
  CHECK(cfg->classic.class_id == 2);
  CHECK(cfg->classic.waterline_weight == 0.5);
  CHECK(cfg->classic.dark_water_level == 60.0);
  CHECK_FALSE(cfg->motion.enabled);
  CHECK(cfg->file.class_id == 1);
}

TEST_CASE("detect config errors name the key", "[detect][config]") {
  auto reader = usvt::config::ConfigReader::from_string(R"(
detect:
  backend: onnx
  onnx:
    nms_iou: 1.5
    class_map: [ship, dinghy]
  classic:
    decode_reduction: 3
    water_guard: 0.5
    reference_follow: 0
    waterline_weight: 1.5
    dark_water_level: -1
)",
                                                        "test.yaml");
  REQUIRE(reader.has_value());
  auto cfg = usvt::detect::load_detect_config(*reader, "detect");
  REQUIRE_FALSE(cfg.has_value());
  const std::string msg = cfg.status().message();
  CHECK_THAT(msg, Catch::Contains("detect.onnx.model"));  // required for the onnx backend
  CHECK_THAT(msg, Catch::Contains("detect.onnx.nms_iou"));
  CHECK_THAT(msg, Catch::Contains("dinghy"));
  CHECK_THAT(msg, Catch::Contains("detect.classic.decode_reduction"));
  CHECK_THAT(msg, Catch::Contains("detect.classic.water_guard"));
  CHECK_THAT(msg, Catch::Contains("detect.classic.reference_follow"));
  CHECK_THAT(msg, Catch::Contains("detect.classic.waterline_weight"));
  CHECK_THAT(msg, Catch::Contains("detect.classic.dark_water_level"));
  CHECK_FALSE(reader->finish().is_ok());
}

TEST_CASE("detect config defaults to the classic backend with the low threshold 0.1", "[detect][config]") {
  ::setenv("USVT_MODEL_DIR", (std::string(USVT_BINARY_DIR) + "/no_such_model_dir").c_str(), 1);
  auto reader = usvt::config::ConfigReader::from_string("detect: {}\n");
  REQUIRE(reader.has_value());
  auto cfg = usvt::detect::load_detect_config(*reader, "detect");
  REQUIRE(cfg.has_value());
  CHECK(cfg->backend == usvt::detect::Backend::kClassic);
  CHECK(cfg->score_threshold == 0.1);
  CHECK(cfg->onnx.input_width == 640);
  CHECK(cfg->onnx.class_map == std::vector<int>{0, 1, 2});
}

namespace {

// backend auto looks for the get-models model under $USVT_MODEL_DIR: point it at `dir` for one test.
struct ModelDirOverride {
  explicit ModelDirOverride(const std::string& dir) { ::setenv("USVT_MODEL_DIR", dir.c_str(), 1); }
  ~ModelDirOverride() { ::unsetenv("USVT_MODEL_DIR"); }
  ModelDirOverride(const ModelDirOverride&) = delete;
  ModelDirOverride& operator=(const ModelDirOverride&) = delete;
};

std::string scratch_dir(const std::string& name) {
  const std::string dir = std::string(USVT_BINARY_DIR) + "/test_scratch/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("backend auto without an installed model is classic and says why", "[detect][config]") {
  ModelDirOverride env(scratch_dir("detect_auto_empty"));
  auto reader = usvt::config::ConfigReader::from_string("detect: {backend: auto}\n");
  REQUIRE(reader.has_value());
  auto cfg = usvt::detect::load_detect_config(*reader, "detect");
  REQUIRE(cfg.has_value());
  CHECK(cfg->backend == usvt::detect::Backend::kClassic);
  CHECK_THAT(cfg->backend_note, Catch::Contains("get-models") && Catch::Contains("classic"));
}

TEST_CASE("backend auto with the installed model is onnx with the nanodet preset", "[detect][config]") {
  const std::string dir = scratch_dir("detect_auto_model");
  std::ofstream(dir + "/nanodet-g-416.onnx") << "not loaded by the config";
  ModelDirOverride env(dir);
  auto reader =
      usvt::config::ConfigReader::from_string("detect: {onnx: {coco_map: ['boat:boat', 'car:vessel']}}\n");
  REQUIRE(reader.has_value());
  auto cfg = usvt::detect::load_detect_config(*reader, "detect");
  REQUIRE(cfg.has_value());
  CHECK(cfg->backend == usvt::detect::Backend::kOnnx);
  CHECK(cfg->onnx.model_path.empty());  // not "a configured model" (usvt-bench scores only those)
  CHECK(cfg->onnx.installed_model == dir + "/nanodet-g-416.onnx");
  CHECK(cfg->onnx.model() == cfg->onnx.installed_model);
  CHECK(cfg->onnx.preset == "nanodet");
  CHECK(cfg->onnx.input_width == 416);
  CHECK_FALSE(cfg->onnx.swap_rb);
  CHECK(cfg->onnx.mean == std::vector<double>{103.53, 116.28, 123.675});
  CHECK(cfg->onnx.std_dev == std::vector<double>{57.375, 57.12, 58.395});
  CHECK(cfg->onnx.letterbox == usvt::detect::LetterboxMode::kCenterWarp);
  CHECK(cfg->onnx.layout == usvt::detect::YoloLayout::kNanodet);
  REQUIRE(cfg->onnx.class_map.size() == 80);
  CHECK(cfg->onnx.class_map[8] == 1);   // boat -> boat
  CHECK(cfg->onnx.class_map[2] == 2);   // car -> vessel, as configured
  CHECK(cfg->onnx.class_map[0] == -1);  // person dropped
}

TEST_CASE("nanodet keys with bad values are named", "[detect][config]") {
  auto reader = usvt::config::ConfigReader::from_string(R"(
detect:
  backend: onnx
  onnx:
    model: m.onnx
    preset: yolo
    classes: coco
    coco_map: [boat:boat, dinghy:boat, 'car']
    letterbox: stretch
    device: tpu
    strides: [8, 16]
)",
                                                        "test.yaml");
  REQUIRE(reader.has_value());
  auto cfg = usvt::detect::load_detect_config(*reader, "detect");
  REQUIRE_FALSE(cfg.has_value());
  const std::string msg = cfg.status().message();
  CHECK_THAT(msg, Catch::Contains("detect.onnx.preset"));
  CHECK_THAT(msg, Catch::Contains("dinghy:boat"));
  CHECK_THAT(msg, Catch::Contains("'car'"));
  CHECK_THAT(msg, Catch::Contains("detect.onnx.letterbox"));
  CHECK_THAT(msg, Catch::Contains("detect.onnx.device"));
  CHECK_THAT(msg, Catch::Contains("detect.onnx.outputs"));  // 6 names for 2 strides
}
