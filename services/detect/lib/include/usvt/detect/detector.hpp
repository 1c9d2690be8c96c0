#pragma once
// The detector interface of the detect stage: one CameraFrame in, one FrameDetections out. No DDS and no
// OpenCV in this header. Backends (classic, onnx, file) are chosen by DetectorConfig::backend; a later
// TensorRT backend fits behind the same interface.
//
//   auto cfg = usvt::detect::load_detect_config(reader, "detect");
//   USVT_RETURN_IF_ERROR(reader.finish());
//   auto detector = usvt::detect::make_detector(*cfg);      // loads and checks the model once
//   if (!detector) return detector.status();                 // e.g. "onnx model 'm.onnx': ..."
//   auto dets = (*detector)->detect(frame);                  // per frame
//
// A Detector is not thread-safe: call it from one thread (the DDS process has one per camera).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/detect/config.hpp"
#include "usvt/types/perception.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::detect {

// Counters since construction. Every failed frame increments frames_failed and exactly one cause. With the
// file backend, pixels serve only the motion estimate: a frame whose pixels are bad still succeeds (invalid
// motion) and counts only its cause.
struct DetectorHealth {
  std::uint64_t frames_in = 0;
  std::uint64_t frames_ok = 0;
  std::uint64_t frames_failed = 0;
  std::uint64_t decode_failures = 0;     // JPEG/PNG incomplete, foreign, header size 0 or over the limit,
                                         // undecodable, or empty
  std::uint64_t bad_frames = 0;          // metadata wrong: BGR8 byte count, size != header, over the limit
  std::uint64_t inference_failures = 0;  // the backend failed on a decoded image (OpenCV exception)
  std::uint64_t detections_out = 0;
  std::uint64_t motion_valid = 0;    // frames whose GlobalMotion is valid
  std::uint64_t motion_invalid = 0;  // frames whose GlobalMotion fell back to invalid (incl. the first one)
  // Wall time spent, summed over frames [ms]: decoding the frame, the backend (preprocessing, inference,
  // decoding, NMS), the motion estimate.
  double decode_ms = 0.0;
  double backend_ms = 0.0;
  double motion_ms = 0.0;
};

class Detector {
 public:
  virtual ~Detector() = default;
  Detector() = default;
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;

  // Detections of one frame in full-resolution image pixels, sequence/frame/stamp copied from the frame,
  // sorted by decreasing score, all with score >= score_threshold. Errors (the frame is counted, never
  // thrown):
  //   kParseError      encoded data (JPEG, or PNG under the same encoding) that is incomplete
  //   ("<seq>:<frame>:
  //                    not a complete JPEG: <reason with marker and offset> (<n> bytes)"), neither format,
  //                    of a header size 0 or over the limit (16384 px a side, 2^26 px), or that does not
  //                    decode ("<seq>:<frame>: JPEG decode failed (<n> bytes)")
  //   kInvalidArgument BGR8 data whose size is not width * height * 3, zero width/height, a header size
  //                    that differs from the frame's width_px/height_px (where given), or metadata over the
  //                    limit
  //   kInternal        the backend failed on a decoded image
  [[nodiscard]] virtual Expected<FrameDetections> detect(const CameraFrame& frame) = 0;

  // The frames in their order, each result as detect() gives it (counters too), handed to `done` as soon as
  // it is ready, before the next frame's. The library's detector decodes the following frames' pixels on a
  // second thread meanwhile, so a batch costs about max(decode, the rest) a frame instead of their sum: the
  // DDS stage passes what it took from its queue. This default calls detect() frame by frame.
  using FrameDone = std::function<void(std::size_t index, Expected<FrameDetections> result)>;
  virtual void detect_each(const std::vector<CameraFrame>& frames, const FrameDone& done);

  [[nodiscard]] virtual DetectorHealth health() const = 0;

  // One line for the start-up log: backend, model file, input size, layout, classes.
  [[nodiscard]] virtual std::string describe() const = 0;

  // Where the time went, as mean milliseconds per frame since construction: decode, the backend's own steps
  // where it times them (onnx: input, forward, output decoding + NMS), motion. Empty before the first frame.
  [[nodiscard]] virtual std::string timing() const = 0;
};

// Builds the configured backend. Errors:
//   kNotFound     onnx model or det.txt file does not exist (message names the file)
//   kParseError   model not loadable by OpenCV DNN, or output shape not a YOLO layout (names file and shapes)
//   kInvalidArgument inconsistent configuration (e.g. forced layout that does not fit the output shape)
[[nodiscard]] Expected<std::unique_ptr<Detector>> make_detector(const DetectorConfig& config);

// Whether this OpenCV's ONNX importer computes Sub(constant, tensor) as written. Some releases compute
// tensor - constant instead (OpenCV issue 20852: Debian bullseye's 4.5.1 does, bookworm's 4.6.0 does not),
// which breaks YOLOv8's box decoding (anchors minus the left/top distances): the onnx backend logs an error
// when it loads a model on such an OpenCV. Checked once with a one-node model.
[[nodiscard]] bool opencv_onnx_sub_constant_first_ok();

}  // namespace usvt::detect
