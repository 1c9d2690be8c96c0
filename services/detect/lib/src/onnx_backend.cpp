#include "onnx_backend.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <numeric>
#include <sstream>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/common/log.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/detect/nanodet_decode.hpp"
#include "usvt/detect/yolo_decode.hpp"

namespace usvt::detect {

namespace {

std::vector<int> mat_shape(const cv::Mat& m) {
  std::vector<int> shape;
  for (int i = 0; i < m.dims; ++i)
    shape.push_back(m.size[i]);
  return shape;
}

// Milliseconds since `start`, which moves to now.
double lap(std::chrono::steady_clock::time_point& start) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - start).count();
  start = now;
  return ms;
}

// What the probe pass learnt about the outputs: one YOLO tensor, or NanoDet's tensors per stride.
struct OutputPlan {
  bool nanodet = false;
  LayoutDecision yolo;
  NanodetShape nanodet_shape;
  std::vector<std::string> names;  // nanodet: forward these, in config order
  std::vector<std::vector<int>> shapes;
};

class OnnxBackend final : public DetectorBackend {
 public:
  OnnxBackend(const OnnxConfig& config, double score_threshold, cv::dnn::Net net, OutputPlan plan)
      : config_(config), net_(std::move(net)), plan_(std::move(plan)) {
    params_.score_threshold = score_threshold;
    params_.class_map = config.class_map;
    params_.max_candidates = config.max_candidates;
    nanodet_params_.num_classes = plan_.nanodet_shape.num_classes;
    nanodet_params_.reg_max = config.reg_max;
    nanodet_params_.input_width = config.input_width;
    nanodet_params_.input_height = config.input_height;
    nanodet_params_.score_threshold = score_threshold;
    nanodet_params_.class_map = config.class_map;
    nanodet_params_.raw_classes = config.raw_classes;
    nanodet_params_.max_candidates = config.max_candidates;
    if (config.raw_classes) {
      params_.class_map.resize(static_cast<std::size_t>(std::max(plan_.yolo.num_classes, 0)));
      std::iota(params_.class_map.begin(), params_.class_map.end(), 0);
    }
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

  [[nodiscard]] Expected<std::vector<Detection>> run(const CameraFrame& frame,
                                                     const DecodedImage& image) override {
    const int w = image.bgr.cols;
    const int h = image.bgr.rows;
    auto start = std::chrono::steady_clock::now();
    make_input(image.bgr);
    fill_blob();
    input_ms_ += lap(start);
    std::vector<cv::Mat> outputs;
    try {
      net_.setInput(blob_);
      if (plan_.nanodet) {
        net_.forward(outputs, plan_.names);
      } else {
        outputs.push_back(net_.forward());
      }
    } catch (const cv::Exception& e) {
      return Status(StatusCode::kInternal,
                    "onnx model '" + config_.model() + "': forward failed: " + e.what());
    }
    forward_ms_ += lap(start);
    USVT_RETURN_IF_ERROR(check_outputs(outputs));
    if (!config_.dump_dir.empty()) dump_tensors(frame, outputs);
    std::vector<Detection> candidates = plan_.nanodet
                                            ? decode_nanodet(nanodet_levels(outputs), nanodet_params_)
                                            : decode_yolo(outputs[0].ptr<float>(), plan_.yolo, params_);
    // The count is read before the move: argument evaluation order is unspecified (aarch64 GCC moves first).
    const int max_out = static_cast<int>(candidates.size());
    candidates = nms_class_aware(std::move(candidates), config_.nms_iou, max_out);
    for (auto& d : candidates) {
      const BoxTlwh b = to_image(d.box, w, h);
      d.box = BoxTlwh{b.left * image.to_full_x, b.top * image.to_full_y, b.width * image.to_full_x,
                      b.height * image.to_full_y};
    }
    output_ms_ += lap(start);
    return candidates;
  }

  [[nodiscard]] std::string timing(std::uint64_t frames) const override {
    if (frames == 0) return {};
    const double n = static_cast<double>(frames);
    std::ostringstream out;
    out.setf(std::ios::fixed);
    out.precision(2);
    out << "input " << input_ms_ / n << ", forward " << forward_ms_ / n << ", output " << output_ms_ / n;
    return out.str();
  }

  [[nodiscard]] std::string describe() const override {
    std::ostringstream out;
    out << "onnx backend: model '" << config_.model() << "' (preset " << config_.preset << "), input "
        << config_.input_width << "x" << config_.input_height << " " << (config_.swap_rb ? "RGB" : "BGR")
        << (config_.letterbox == LetterboxMode::kPad ? ", padded letterbox" : ", centre warp") << ", device "
        << to_string(config_.device) << ", ";
    if (plan_.nanodet) {
      out << "nanodet outputs";
      for (std::size_t i = 0; i < plan_.names.size(); ++i)
        out << " " << plan_.names[i] << shape_to_string(plan_.shapes[i]);
      out << " (" << plan_.nanodet_shape.num_classes << " classes, reg_max " << config_.reg_max << ")";
    } else {
      out << "output " << shape_to_string(plan_.shapes[0]) << " decoded as " << to_string(plan_.yolo.layout)
          << " (" << plan_.yolo.num_boxes << " boxes, " << plan_.yolo.num_classes << " classes)";
    }
    out << ", classes " << (config_.raw_classes ? "the model's own" : "mapped to usvt's") << ", NMS IoU "
        << config_.nms_iou;
    return out.str();
  }

 private:
  std::vector<NanodetLevel> nanodet_levels(const std::vector<cv::Mat>& outputs) const {
    std::vector<NanodetLevel> levels;
    for (std::size_t i = 0; i < config_.strides.size(); ++i) {
      levels.push_back(NanodetLevel{config_.strides[i], plan_.nanodet_shape.grid_width[i],
                                    plan_.nanodet_shape.grid_height[i], outputs[2 * i].ptr<float>(),
                                    outputs[2 * i + 1].ptr<float>()});
    }
    return levels;
  }

  // The outputs still have the probe's shapes (a model whose shapes depend on the input is not supported).
  [[nodiscard]] Status check_outputs(const std::vector<cv::Mat>& outputs) const {
    if (outputs.size() != plan_.shapes.size()) {
      return Status(StatusCode::kInternal, "onnx model '" + config_.model() +
                                               "': " + std::to_string(outputs.size()) +
                                               " outputs, expected " + std::to_string(plan_.shapes.size()));
    }
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      if (mat_shape(outputs[i]) != plan_.shapes[i] || outputs[i].type() != CV_32F ||
          !outputs[i].isContinuous()) {
        return Status(StatusCode::kInternal, "onnx model '" + config_.model() + "': output " +
                                                 std::to_string(i) + " changed to " +
                                                 shape_to_string(mat_shape(outputs[i])));
      }
    }
    return Status();
  }

  // Writes <dump_dir>/<sequence>_<frame>.input.f32 (the NCHW blob) and .<output name>.f32 per output, raw
  // little-endian float32, so another runtime can be fed the same input and compared. A failed write is
  // logged (the first, then every 100th) and never fails the frame.
  void dump_tensors(const CameraFrame& frame, const std::vector<cv::Mat>& outputs) {
    const std::string stem = config_.dump_dir + "/" + frame.sequence + "_" + std::to_string(frame.frame);
    bool ok = write_f32(stem + ".input.f32", blob_);
    const std::vector<std::string> names = plan_.nanodet ? plan_.names : std::vector<std::string>{"output"};
    for (std::size_t i = 0; i < outputs.size() && i < names.size(); ++i)
      ok = write_f32(stem + "." + names[i] + ".f32", outputs[i]) && ok;
    if (!ok && dump_failures_++ % 100 == 0) {
      usvt::log::get().warn("onnx backend: cannot write tensors under '{}' ({} failures)", stem,
                            dump_failures_);
    }
  }

  static bool write_f32(const std::string& path, const cv::Mat& m) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(m.ptr<float>()),
              static_cast<std::streamsize>(m.total() * sizeof(float)));
    return static_cast<bool>(out);
  }

  // Decoded image -> input_ (input_width x input_height BGR8) by the configured letterbox.
  void make_input(const cv::Mat& bgr) {
    const cv::Scalar border = cv::Scalar::all(config_.pad_value);
    if (config_.letterbox == LetterboxMode::kCenterWarp) {
      warp_ = make_center_warp(bgr.cols, bgr.rows, config_.input_width, config_.input_height);
      const cv::Matx23d m(warp_.scale, 0.0, warp_.offset_x, 0.0, warp_.scale, warp_.offset_y);
      cv::warpAffine(bgr, input_, m, cv::Size(config_.input_width, config_.input_height), cv::INTER_LINEAR,
                     cv::BORDER_CONSTANT, border);
      return;
    }
    lb_ = make_letterbox(bgr.cols, bgr.rows, config_.input_width, config_.input_height);
    if (lb_.resized_width == bgr.cols && lb_.resized_height == bgr.rows) {
      resized_ = bgr;
    } else {
      cv::resize(bgr, resized_, cv::Size(lb_.resized_width, lb_.resized_height), 0, 0, cv::INTER_LINEAR);
    }
    const int pad_left = static_cast<int>(lb_.pad_x);
    const int pad_top = static_cast<int>(lb_.pad_y);
    cv::copyMakeBorder(resized_, input_, pad_top, config_.input_height - lb_.resized_height - pad_top,
                       pad_left, config_.input_width - lb_.resized_width - pad_left, cv::BORDER_CONSTANT,
                       border);
  }

  [[nodiscard]] BoxTlwh to_image(const BoxTlwh& box, int w, int h) const {
    return config_.letterbox == LetterboxMode::kCenterWarp ? unwarp(box, warp_, w, h)
                                                           : unletterbox(box, lb_, w, h);
  }

  // input_ -> NCHW float blob: (pixel * scale - mean[c]) / std[c] in the network's channel order.
  void fill_blob() {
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
  OutputPlan plan_;
  DecodeParams params_;
  NanodetParams nanodet_params_;
  int blob_sizes_[4]{};
  cv::Mat blob_;
  cv::Mat resized_;
  cv::Mat input_;
  Letterbox lb_;
  CenterWarp warp_;
  std::uint64_t dump_failures_ = 0;
  double input_ms_ = 0.0;  // [ms] summed: letterbox + blob, forward, output decoding + NMS
  double forward_ms_ = 0.0;
  double output_ms_ = 0.0;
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

namespace {

// OpenCV DNN backend and target for the configured device; kUnsupported when this OpenCV cannot run it.
Status select_device(cv::dnn::Net& net, DnnDevice device, const std::string& what) {
  if (device == DnnDevice::kCpu) {
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return Status();
  }
  const cv::dnn::Target target =
      device == DnnDevice::kCuda ? cv::dnn::DNN_TARGET_CUDA : cv::dnn::DNN_TARGET_CUDA_FP16;
  const std::vector<cv::dnn::Target> targets = cv::dnn::getAvailableTargets(cv::dnn::DNN_BACKEND_CUDA);
  if (std::find(targets.begin(), targets.end(), target) == targets.end()) {
    return Status(StatusCode::kUnsupported,
                  what + ": onnx.device " + to_string(device) +
                      " needs OpenCV DNN built with CUDA and cuDNN "
                      "(OPENCV_DNN_CUDA), and this OpenCV " CV_VERSION
                      " offers no such target; use "
                      "onnx.device: cpu, or an OpenCV built with CUDA (docs/detect.md, JetPack)");
  }
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_CUDA);
  net.setPreferableTarget(target);
  return Status();
}

bool wants_nanodet(const cv::dnn::Net& net, const OnnxConfig& config) {
  if (config.layout == YoloLayout::kNanodet) return true;
  if (config.layout != YoloLayout::kAuto) return false;
  const std::vector<std::string> outs = net.getUnconnectedOutLayersNames();
  return outs.size() > 1;
}

// One forward pass on a grey input fixes the output shapes and the layout before the first frame.
Expected<OutputPlan> probe_outputs(cv::dnn::Net& net, const OnnxConfig& config, const std::string& what) {
  const std::vector<int> input_shape{1, 3, config.input_height, config.input_width};
  cv::Mat probe(4, input_shape.data(), CV_32F, cv::Scalar(0.5));
  OutputPlan plan;
  plan.nanodet = wants_nanodet(net, config);
  std::vector<cv::Mat> outputs;
  try {
    net.setInput(probe);
    if (plan.nanodet) {
      plan.names = config.output_names;
      net.forward(outputs, plan.names);
    } else {
      outputs.push_back(net.forward());
    }
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kParseError,
                  what + ": forward pass with input " + shape_to_string(input_shape) +
                      (plan.nanodet ? " to the outputs named by onnx.outputs" : "") +
                      " failed (input size or output names wrong for this model?): " + e.err);
  }
  for (const auto& m : outputs) {
    plan.shapes.push_back(mat_shape(m));
    if (m.type() != CV_32F) {
      return Status(StatusCode::kParseError,
                    what + ": output " + shape_to_string(plan.shapes.back()) + " is not float32");
    }
  }
  const int known_classes = static_cast<int>(config.class_map.size());
  if (plan.nanodet) {
    auto shape = check_nanodet_shapes(plan.shapes, plan.names, config.strides, config.reg_max,
                                      config.input_width, config.input_height);
    if (!shape) return Status(shape.status().code(), what + ": " + shape.status().message());
    plan.nanodet_shape = *shape;
  } else {
    auto layout = decide_layout(plan.shapes[0], config.layout, known_classes);
    if (!layout) {
      return Status(layout.status().code(),
                    what + " (input " + shape_to_string(input_shape) + "): " + layout.status().message());
    }
    plan.yolo = *layout;
  }
  const int model_classes = plan.nanodet ? plan.nanodet_shape.num_classes : plan.yolo.num_classes;
  if (!config.raw_classes && model_classes > known_classes) {
    usvt::log::get().warn("{}: {} model classes, the class table lists {}; the others are dropped", what,
                          model_classes, known_classes);
  }
  return plan;
}

}  // namespace

Expected<std::unique_ptr<DetectorBackend>> make_onnx_backend(const OnnxConfig& config,
                                                             double score_threshold) {
  const std::string what = "onnx model '" + config.model() + "'";
  if (!std::ifstream(config.model(), std::ios::binary).good()) {
    return Status(StatusCode::kNotFound, what + ": file not found or unreadable");
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(config.model());
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kParseError, what + ": OpenCV DNN cannot load it: " + e.err);
  }
  if (net.empty()) return Status(StatusCode::kParseError, what + ": OpenCV DNN loaded an empty network");
  USVT_RETURN_IF_ERROR(select_device(net, config.device, what));
  auto plan = probe_outputs(net, config, what);
  if (!plan) return plan.status();
  if (!opencv_onnx_sub_constant_first_ok()) {
    usvt::log::get().error(
        "{}: OpenCV {} computes ONNX Sub(constant, tensor) as tensor - constant (OpenCV issue 20852): a "
        "model that "
        "subtracts from a constant, as YOLOv8's box decoding does (anchors - distances), gets wrong boxes; "
        "use an OpenCV without that bug (4.6 is correct)",
        what, CV_VERSION);
  }
  auto backend = std::make_unique<OnnxBackend>(config, score_threshold, std::move(net), std::move(*plan));
  usvt::log::get().info("{}", backend->describe());
  return std::unique_ptr<DetectorBackend>(std::move(backend));
}

}  // namespace usvt::detect
