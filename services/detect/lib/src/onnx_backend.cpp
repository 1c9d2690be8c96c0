#include "onnx_backend.hpp"

#include <fstream>
#include <sstream>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/common/log.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/detect/yolo_decode.hpp"

namespace usvt::detect {

namespace {

std::vector<int> mat_shape(const cv::Mat& m) {
  std::vector<int> shape;
  for (int i = 0; i < m.dims; ++i)
    shape.push_back(m.size[i]);
  return shape;
}

class OnnxBackend final : public DetectorBackend {
 public:
  OnnxBackend(const OnnxConfig& config, double score_threshold, cv::dnn::Net net, LayoutDecision layout,
              std::vector<int> output_shape)
      : config_(config), net_(std::move(net)), layout_(layout), output_shape_(std::move(output_shape)) {
    params_.score_threshold = score_threshold;
    params_.class_map = config.class_map;
    params_.max_candidates = config.max_candidates;
    blob_sizes_[0] = 1;
    blob_sizes_[1] = 3;
    blob_sizes_[2] = config.input_height;
    blob_sizes_[3] = config.input_width;
    blob_.create(4, blob_sizes_, CV_32F);
  }

  [[nodiscard]] int decode_reduction(int full_width, int full_height) const override {
    if (full_width <= 0 || full_height <= 0) return 1;
    const Letterbox lb = make_letterbox(full_width, full_height, config_.input_width, config_.input_height);
    int reduction = 1;
    for (int r : {2, 4, 8}) {
      if (full_width / r >= lb.resized_width && full_height / r >= lb.resized_height) reduction = r;
    }
    return reduction;
  }

  [[nodiscard]] Expected<std::vector<Detection>> run(const CameraFrame& /*frame*/,
                                                     const DecodedImage& image) override {
    const int w = image.bgr.cols;
    const int h = image.bgr.rows;
    const Letterbox lb = make_letterbox(w, h, config_.input_width, config_.input_height);
    fill_blob(image.bgr, lb);
    cv::Mat output;
    try {
      net_.setInput(blob_);
      output = net_.forward();
    } catch (const cv::Exception& e) {
      return Status(StatusCode::kInternal,
                    "onnx model '" + config_.model_path + "': forward failed: " + e.what());
    }
    if (mat_shape(output) != output_shape_ || output.type() != CV_32F || !output.isContinuous()) {
      return Status(StatusCode::kInternal, "onnx model '" + config_.model_path +
                                               "': output shape changed to " +
                                               shape_to_string(mat_shape(output)));
    }
    std::vector<Detection> candidates = decode_yolo(output.ptr<float>(), layout_, params_);
    // The count is read before the move: argument evaluation order is unspecified (aarch64 GCC moves first).
    const int max_out = static_cast<int>(candidates.size());
    candidates = nms_class_aware(std::move(candidates), config_.nms_iou, max_out);
    for (auto& d : candidates) {
      const BoxTlwh b = unletterbox(d.box, lb, w, h);
      d.box = BoxTlwh{b.left * image.to_full_x, b.top * image.to_full_y, b.width * image.to_full_x,
                      b.height * image.to_full_y};
    }
    return candidates;
  }

  [[nodiscard]] std::string describe() const override {
    std::ostringstream out;
    out << "onnx backend: model '" << config_.model_path << "', input " << config_.input_width << "x"
        << config_.input_height << " " << (config_.swap_rb ? "RGB" : "BGR") << ", output "
        << shape_to_string(output_shape_) << " decoded as " << to_string(layout_.layout) << " ("
        << layout_.num_boxes << " boxes, " << layout_.num_classes << " classes), NMS IoU " << config_.nms_iou;
    return out.str();
  }

 private:
  // Letterboxed image -> NCHW float blob: (pixel * scale - mean[c]) / std[c] in the network's channel order.
  void fill_blob(const cv::Mat& bgr, const Letterbox& lb) {
    if (lb.resized_width == bgr.cols && lb.resized_height == bgr.rows) {
      resized_ = bgr;
    } else {
      cv::resize(bgr, resized_, cv::Size(lb.resized_width, lb.resized_height), 0, 0, cv::INTER_LINEAR);
    }
    const int pad_left = static_cast<int>(lb.pad_x);
    const int pad_top = static_cast<int>(lb.pad_y);
    cv::copyMakeBorder(resized_, input_, pad_top, config_.input_height - lb.resized_height - pad_top,
                       pad_left, config_.input_width - lb.resized_width - pad_left, cv::BORDER_CONSTANT,
                       cv::Scalar::all(config_.pad_value));
    const int plane = config_.input_width * config_.input_height;
    float* dst = blob_.ptr<float>();
    float gain[3];
    float offset[3];
    for (int c = 0; c < 3; ++c) {
      gain[c] = static_cast<float>(config_.scale / config_.std_dev[static_cast<std::size_t>(c)]);
      offset[c] = static_cast<float>(-config_.mean[static_cast<std::size_t>(c)] /
                                     config_.std_dev[static_cast<std::size_t>(c)]);
    }
    // Source channel of network channel c: BGR order as decoded, reversed for RGB.
    const int src_of[3] = {config_.swap_rb ? 2 : 0, 1, config_.swap_rb ? 0 : 2};
    for (int y = 0; y < input_.rows; ++y) {
      const std::uint8_t* row = input_.ptr<std::uint8_t>(y);
      const int base = y * input_.cols;
      for (int x = 0; x < input_.cols; ++x) {
        for (int c = 0; c < 3; ++c) {
          dst[c * plane + base + x] = static_cast<float>(row[3 * x + src_of[c]]) * gain[c] + offset[c];
        }
      }
    }
  }

  OnnxConfig config_;
  cv::dnn::Net net_;
  LayoutDecision layout_;
  std::vector<int> output_shape_;
  DecodeParams params_;
  int blob_sizes_[4]{};
  cv::Mat blob_;
  cv::Mat resized_;
  cv::Mat input_;
};

}  // namespace

bool opencv_onnx_sub_constant_first_ok() {
  static const bool ok = [] {
    // y = Sub(c, x) with the initializer c = [1, 2, 3, 4] of shape [1, 2, 2], opset 12 (serialized by onnx).
    static const unsigned char kModel[] = {
        0x08, 0x07, 0x12, 0x00, 0x3a, 0x67, 0x0a, 0x11, 0x0a, 0x01, 0x63, 0x0a, 0x01, 0x78, 0x12, 0x01, 0x79,
        0x1a, 0x01, 0x79, 0x22, 0x03, 0x53, 0x75, 0x62, 0x12, 0x01, 0x70, 0x2a, 0x1d, 0x08, 0x01, 0x08, 0x02,
        0x08, 0x02, 0x10, 0x01, 0x42, 0x01, 0x63, 0x4a, 0x10, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40,
        0x00, 0x00, 0x40, 0x40, 0x00, 0x00, 0x80, 0x40, 0x5a, 0x17, 0x0a, 0x01, 0x78, 0x12, 0x12, 0x0a, 0x10,
        0x08, 0x01, 0x12, 0x0c, 0x0a, 0x02, 0x08, 0x01, 0x0a, 0x02, 0x08, 0x02, 0x0a, 0x02, 0x08, 0x02, 0x62,
        0x17, 0x0a, 0x01, 0x79, 0x12, 0x12, 0x0a, 0x10, 0x08, 0x01, 0x12, 0x0c, 0x0a, 0x02, 0x08, 0x01, 0x0a,
        0x02, 0x08, 0x02, 0x0a, 0x02, 0x08, 0x02, 0x42, 0x04, 0x0a, 0x00, 0x10, 0x0c,
    };
    try {
      cv::dnn::Net net = cv::dnn::readNetFromONNX(reinterpret_cast<const char*>(kModel), sizeof(kModel));
      net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
      net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
      const int shape[3] = {1, 2, 2};
      cv::Mat x(3, shape, CV_32F, cv::Scalar(0.5));
      net.setInput(x);
      const cv::Mat y = net.forward();
      if (y.type() != CV_32F || y.total() != 4) return false;
      const float* v = y.ptr<float>();
      return v[0] == 0.5F && v[1] == 1.5F && v[2] == 2.5F && v[3] == 3.5F;
    } catch (const cv::Exception&) {
      return false;
    }
  }();
  return ok;
}

Expected<std::unique_ptr<DetectorBackend>> make_onnx_backend(const OnnxConfig& config,
                                                             double score_threshold) {
  const std::string what = "onnx model '" + config.model_path + "'";
  if (!std::ifstream(config.model_path, std::ios::binary).good()) {
    return Status(StatusCode::kNotFound, what + ": file not found or unreadable");
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(config.model_path);
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kParseError, what + ": OpenCV DNN cannot load it: " + e.err);
  }
  if (net.empty()) return Status(StatusCode::kParseError, what + ": OpenCV DNN loaded an empty network");
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  // One forward pass on a grey input fixes the output shape before the first frame.
  const std::vector<int> input_shape{1, 3, config.input_height, config.input_width};
  cv::Mat probe(4, input_shape.data(), CV_32F, cv::Scalar(0.5));
  cv::Mat output;
  try {
    net.setInput(probe);
    output = net.forward();
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kParseError, what + ": forward pass with input " +
                                               shape_to_string(input_shape) +
                                               " failed (input size wrong for this model?): " + e.err);
  }
  const std::vector<int> output_shape = mat_shape(output);
  if (output.type() != CV_32F) {
    return Status(StatusCode::kParseError,
                  what + ": output " + shape_to_string(output_shape) + " is not float32");
  }
  auto layout = decide_layout(output_shape, config.layout, static_cast<int>(config.class_map.size()));
  if (!layout) {
    return Status(layout.status().code(),
                  what + " (input " + shape_to_string(input_shape) + "): " + layout.status().message());
  }
  if (layout->num_classes > static_cast<int>(config.class_map.size())) {
    usvt::log::get().warn("{}: {} model classes, class_map lists {}; the others are dropped", what,
                          layout->num_classes, config.class_map.size());
  }
  if (!opencv_onnx_sub_constant_first_ok()) {
    usvt::log::get().error(
        "{}: OpenCV {} computes ONNX Sub(constant, tensor) as tensor - constant (OpenCV issue 20852): a "
        "model that "
        "subtracts from a constant, as YOLOv8's box decoding does (anchors - distances), gets wrong boxes; "
        "use an OpenCV without that bug (4.6 is correct)",
        what, CV_VERSION);
  }
  auto backend =
      std::make_unique<OnnxBackend>(config, score_threshold, std::move(net), *layout, output_shape);
  usvt::log::get().info("{}", backend->describe());
  return std::unique_ptr<DetectorBackend>(std::move(backend));
}

}  // namespace usvt::detect
