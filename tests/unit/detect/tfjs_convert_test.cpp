// services/detect/models/tfjs_to_onnx.py on a small TF.js graph written by make_tfjs_fixture.py at build time
// (the onnx-tf export pattern of the shipped NanoDet): OpenCV DNN on the converted model gives the numpy
// reference of the original graph. No network: the real model is checked in tests/models.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

namespace {

std::string fixture(const std::string& name) {
  return std::string(USVT_DETECT_MODEL_DIR) + "/tfjs_fixture/" + name;
}

std::vector<float> read_f32(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  REQUIRE(in.good());
  const auto bytes = static_cast<std::size_t>(in.tellg());
  std::vector<float> v(bytes / sizeof(float));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(bytes));
  return v;
}

float max_abs_diff(const cv::Mat& got, const std::vector<float>& want) {
  REQUIRE(got.total() == want.size());
  float worst = 0.0F;
  const float* g = got.ptr<float>();
  for (std::size_t i = 0; i < want.size(); ++i)
    worst = std::max(worst, std::fabs(g[i] - want[i]));
  return worst;
}

}  // namespace

TEST_CASE("a converted TF.js graph computes what the original graph does, outputs named as asked",
          "[detect][tfjs]") {
  cv::dnn::Net net = cv::dnn::readNetFromONNX(fixture("converted.onnx"));
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  std::vector<float> input = read_f32(fixture("input.f32"));
  const int shape[4] = {1, 2, 6, 6};
  REQUIRE(input.size() == 72);
  net.setInput(cv::Mat(4, shape, CV_32F, input.data()));
  std::vector<cv::Mat> outs;
  net.forward(outs, std::vector<cv::String>{"scores", "dists"});
  REQUIRE(outs.size() == 2);
  CHECK(outs[0].size[0] == 1);
  CHECK(outs[0].size[1] == 9);
  CHECK(outs[0].size[2] == 1);
  CHECK(outs[1].size[1] == 9);
  CHECK(outs[1].size[2] == 2);
  CHECK(max_abs_diff(outs[0], read_f32(fixture("expected_scores.f32"))) < 1e-5F);
  CHECK(max_abs_diff(outs[1], read_f32(fixture("expected_dists.f32"))) < 1e-5F);
}
