#pragma once
// Typed configuration of the detector library, loaded from YAML under a prefix (e.g. "detect"):
//
//   detect:
//     backend: classic            # classic | onnx | file
//     score_threshold: 0.1        # keep detections down to this score (the tracker's second stage needs
//     them) max_detections: 300 onnx: {model: m.onnx, input_width: 640, input_height: 640, channel_order:
//     rgb, scale: 0.00392156862745098,
//            mean: [0, 0, 0], std: [1, 1, 1], pad_value: 114, layout: auto, nms_iou: 0.45,
//            class_map: [ship, boat, vessel]}
//     file: {det_path: seq/det/det.txt, class: boat}
//     classic: {...}              # see ClassicConfig
//     motion: {enabled: true, ...}
//
// Keys of backends that are not selected are still validated when present. docs/detect.md lists every key.

#include <string>
#include <vector>

#include "usvt/common/config.hpp"
#include "usvt/common/status.hpp"

namespace usvt::detect {

enum class Backend { kClassic, kOnnx, kFile };
const char* to_string(Backend backend);

// Output layouts of YOLO exports. kV5: [1, N, 5 + C] rows (cx, cy, w, h, objectness, class scores);
// kV8: [1, 4 + C, N] columns (cx, cy, w, h, class scores), as YOLOv8/v9/v10(one-to-many)/v11 export.
enum class YoloLayout { kAuto, kV5, kV8 };
const char* to_string(YoloLayout layout);

struct OnnxConfig {
  std::string model_path;      // required when backend is onnx
  int input_width = 640;       // [px] network input
  int input_height = 640;      // [px]
  bool swap_rb = true;         // channel_order: rgb (true) or bgr (false); images arrive as BGR
  double scale = 1.0 / 255.0;  // input = (pixel * scale - mean[c]) / std[c], c in the network's channel order
  std::vector<double> mean{0.0, 0.0, 0.0};
  std::vector<double> std_dev{1.0, 1.0, 1.0};
  int pad_value = 114;  // letterbox border grey level [0, 255]
  YoloLayout layout = YoloLayout::kAuto;
  double nms_iou = 0.45;  // class-aware NMS: suppress same-class boxes overlapping more than this
  // Model class index -> usvt class (ObjectClass value); -1 drops that model class. Model classes past the
  // end of the table are dropped too. From YAML: names "ship", "boat", "vessel" or "ignore".
  std::vector<int> class_map{0, 1, 2};
  int max_candidates = 30000;  // safety cap on boxes entering NMS (highest scores kept)
};

struct FileConfig {
  std::string det_path;  // MOT det.txt; required when backend is file
  int class_id = 1;      // det.txt rows carry no class: this one is published (default boat)
};

// Model-free water-scene detector; see docs/detect.md for the method. Sizes in pixels of the work image
// unless named _frac (fraction of the work image width/height).
struct ClassicConfig {
  int decode_reduction = 4;            // JPEG decoded at 1/1, 1/2, 1/4 or 1/8 size
  int work_width = 480;                // [px] width of the work image (downscaled further if larger)
  int horizon_strips = 8;              // vertical strips for the horizon estimate
  double horizon_max_tilt_deg = 10.0;  // reject horizon fits steeper than this (fall back to flat)
  double seed_band_frac = 0.015;       // blobs start in the water and this far above the waterline
  double waterline_step = 24.0;        // [sum of 3 channel grey levels] row-mean change that ends the water
  double deviation_threshold = 4.0;  // robust z-score (vs. row median / MAD) that marks a pixel as foreground
  double noise_floor = 3.0;          // [grey levels] minimum MAD, so flat regions are not over-sensitive
  double noise_ceiling = 10.0;  // [grey levels] maximum sigma, so cluttered rows (shore, buildings) still
                                // show hulls
  int min_area_px = 12;         // smallest blob kept
  double max_width_frac = 0.5;  // wider blobs are shore lines or glare bands
  double max_aspect = 12.0;     // width / height above this is a wave streak
  double horizon_margin_frac = 0.02;  // a blob's bottom must be below horizon - margin (not a cloud or bird)
  int close_kernel_px = 3;            // morphological closing joining hull and superstructure
  double box_padding_frac = 0.0;      // grow boxes by this fraction of their size
  int class_id = 1;                   // published class (ship 0, boat 1, vessel 2)
};

struct MotionConfig {
  bool enabled = true;   // estimate frame-to-frame global motion into FrameDetections::motion
  int work_width = 320;  // [px] grey image width used for flow
  int max_features = 200;
  double feature_quality = 0.01;  // goodFeaturesToTrack quality level
  double min_feature_distance_px = 8.0;
  int min_features = 12;          // fewer corners (black, featureless frame) -> invalid
  int min_inliers = 8;            // fewer RANSAC inliers -> invalid
  double ransac_reproj_px = 2.0;  // [work px]
};

struct DetectorConfig {
  Backend backend = Backend::kClassic;
  double score_threshold = 0.1;  // low threshold: every detection at or above it is published
  int max_detections = 300;      // per frame, highest scores first
  OnnxConfig onnx;
  FileConfig file;
  ClassicConfig classic;
  MotionConfig motion;
};

// Reads `<prefix>.*` (prefix without trailing dot; empty for top level). Problems are recorded in `reader`
// with the full key (e.g. "detect.onnx.nms_iou must be in (0, 1]"); the returned Status is kInvalidArgument
// when any key under the prefix was bad. The caller still calls reader.finish() for unknown keys.
Expected<DetectorConfig> load_detect_config(config::ConfigReader& reader, const std::string& prefix);

}  // namespace usvt::detect
