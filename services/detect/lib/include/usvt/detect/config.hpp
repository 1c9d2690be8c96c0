#pragma once
// Typed configuration of the detector library, loaded from YAML under a prefix (e.g. "detect"):
//
//   detect:
//     backend: auto               # auto | classic | onnx | file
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

// Output layouts. kV5: [1, N, 5 + C] rows (cx, cy, w, h, objectness, class scores); kV8: [1, 4 + C, N]
// columns (cx, cy, w, h, class scores), as YOLOv8/v9/v10(one-to-many)/v11 export; kNanodet: per stride a
// score tensor [1, N, C] and a box-distribution tensor [1, N, 4 (reg_max + 1)] (nanodet_decode.hpp).
enum class YoloLayout { kAuto, kV5, kV8, kNanodet };
const char* to_string(YoloLayout layout);

// How a frame becomes the network input. kPad: resize keeping the aspect, then pad (odd pixel right/bottom);
// kCenterWarp: NanoDet's warp-affine, centred with a fractional border (nanodet_decode.hpp).
enum class LetterboxMode { kPad, kCenterWarp };

// Where OpenCV DNN runs the network. kCuda / kCudaFp16 need an OpenCV built with CUDA (checked at start-up).
enum class DnnDevice { kCpu, kCuda, kCudaFp16 };
const char* to_string(DnnDevice device);

// The file get-models writes: <model dir>/nanodet-g-416.onnx, the model dir being $USVT_MODEL_DIR, else
// $XDG_CACHE_HOME/usvt/models, else $HOME/.cache/usvt/models. Empty when none of them is set.
std::string default_model_path();

struct OnnxConfig {
  // "nanodet": every key below defaults to NanoDet-g 416's values (BGR, mean/std, centre warp, layout
  // nanodet, COCO classes); "none": the YOLO defaults below. Empty in YAML: nanodet when the model is the
  // one get-models installs, else none.
  std::string preset = "none";
  std::string model_path;  // required when backend is onnx (unless installed_model is set)
  // backend auto without onnx.model: the get-models model it found (model_path stays empty, so tools that
  // score "the configured model" do not take it for one). Used when model_path is empty.
  std::string installed_model;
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
  LetterboxMode letterbox = LetterboxMode::kPad;
  // Names of the model's classes: empty (the model's classes are usvt's, mapped by class_map) or the 80
  // COCO names ("classes: coco"), then class_map is built from coco_map ("coco name:usvt class" pairs;
  // every COCO class not listed is dropped).
  std::vector<std::string> class_names;
  std::vector<std::string> coco_map{"boat:boat"};
  // NanoDet layout: strides, bins per side minus one, and the output names, score then distribution tensor
  // per stride in the order of `strides`.
  std::vector<int> strides{8, 16, 32};
  int reg_max = 10;
  std::vector<std::string> output_names{"cls_8", "dis_8", "cls_16", "dis_16", "cls_32", "dis_32"};
  DnnDevice device = DnnDevice::kCpu;
  [[nodiscard]] const std::string& model() const { return model_path.empty() ? installed_model : model_path; }
  // Not a YAML key (usvt-detect --classes model): publish the model's own class index, class_map unused.
  bool raw_classes = false;
  // Not a YAML key (usvt-detect --dump-tensors DIR): write each frame's input blob and raw outputs there.
  std::string dump_dir;
};

struct FileConfig {
  std::string det_path;  // MOT det.txt; required when backend is file
  int class_id = 1;      // det.txt rows carry no class: this one is published (default boat)
};

// Model-free water-scene detector; see docs/detect.md for the method. Sizes in pixels of the work image
// unless named _frac (fraction of the work image width/height).
struct ClassicConfig {
  int decode_reduction = 4;      // JPEG decoded at 1/1, 1/2, 1/4 or 1/8 size
  int work_width = 480;          // [px] width of the work image (downscaled further if larger)
  double water_threshold = 4.0;  // robust z-score (vs. the water colour of the row) still counted as water
  double water_guard = 4.0;      // up to this times water_threshold, a pixel is water if it continues a water
                                 // neighbour within water_step (smooth glare and haze ramps)
  double water_step = 2.0;       // [sigma] neighbour-to-neighbour change still continuing the water
  double water_step_baseline_frac = 0.004;  // the change is also held to water_step against the water pixel
                                            // this fraction of the width back (at least 1 px), so a hull
                                            // edge blurred over a few pixels is not a ramp
  double min_water_frac = 0.02;      // the water ends at the first row with fewer water pixels than this
  double leak_growth_frac = 0.2;     // a row with this much more water than the narrowest row below ends it
  double reference_follow = 0.3;     // how fast the row water colour follows the rows above, in (0, 1]
  double deviation_threshold = 4.0;  // robust z-score that marks a non-water pixel as part of an object
  double noise_floor = 6.0;          // [grey levels] minimum sigma, so flat water is not over-sensitive
  double noise_ceiling = 8.0;        // [grey levels] maximum sigma, so textured rows (glare) still show hulls
  double shore_close_frac = 0.15;    // shoreline: upward spikes of the water top narrower than this are leaks
  int dip_min_px = 2;     // the water top this far below the shoreline marks a hull in front of the bank
  int shore_band_px = 2;  // rows just above the shoreline compared along it with the bank (0: off)
  double shore_band_window_frac = 0.25;  // half-width of the along-shore median that is the bank's colour
  double shore_band_contrast = 80.0;     // [grey levels] a band column this far from the bank's is an object
  int shore_band_min_run_px = 3;         // narrower runs of such columns (snow, glitter) are ignored
  int min_area_px = 6;                   // smallest blob kept
  double max_width_frac = 0.4;           // wider blobs are bank or glare; also the shoreline opening width
  double max_aspect = 12.0;              // width / height above this is a wave streak
  bool despeckle = true;                 // 3x3 median on the object mask (rain, snow, glitter)
  int close_kernel_px = 5;               // morphological closing joining hull pieces (rain, snow split them)
  double rise_contrast = 20.0;  // [grey levels] superstructure: difference to both flanks of the hull's row
  double rise_min_fraction = 0.25;  // share of the hull's columns that must differ (superstructure row)
  double rise_max_ratio = 0.6;      // box height at most this times its width (or the hull's height)
  double nms_iou = 0.5;             // overlapping boxes above this IoU keep only the best score
  double box_padding_frac = 0.0;    // grow boxes by this fraction of their size
  // Score: hulls float, so a blob whose bottom row borders water is likelier a boat than one that does not
  // (lights, bank structure). The score is multiplied by 1 - waterline_weight x (share of bottom columns not
  // bordering water); 0 leaves the score alone.
  double waterline_weight = 0.8;
  // [grey levels] scores are multiplied by min(1, water brightness / this), the brightness being the largest
  // channel median of the bottom rows: in dark scenes the evidence is mostly lights, not hulls. 0: off.
  double dark_water_level = 80.0;
  // Seen from the water, boats are wider than tall; tall blobs are mostly trees and buildings of the bank.
  // Scores are multiplied by min(1, (box width / height) / this). 0: off.
  double min_aspect_for_full_score = 1.5;
  // Tuning aid: when set, each frame's work image is written to this folder as <sequence>_<frame>.png with
  // the water (blue tint), object pixels (yellow), water top (green), shoreline (red) and boxes (magenta).
  // Costs a PNG encode per frame; empty: off.
  std::string debug_dir;
  int class_id = 1;  // published class (ship 0, boat 1, vessel 2)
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
  // YAML `backend: auto` (the default) resolves here: onnx when onnx.model names an existing file or,
  // without onnx.model, when default_model_path() exists (preset nanodet); else classic. `backend_note`
  // says which and why, for the start-up log.
  Backend backend = Backend::kClassic;
  std::string backend_note;
  double score_threshold = 0.1;  // low threshold: every detection at or above it is published
  int max_detections = 300;      // per frame, highest scores first
  OnnxConfig onnx;
  FileConfig file;
  ClassicConfig classic;
  MotionConfig motion;
};

// Reads `<prefix>.*` (prefix without trailing dot; empty for top level) as a config::Section. Problems are
// recorded in `reader` with the full key and file:line (e.g. "detect.yaml:4: key 'detect.onnx.nms_iou' must
// be in (0, 1]"); the returned Status is kInvalidArgument listing every problem of the section (wrong types
// included) when any key under the prefix was bad. The caller still calls reader.finish() for unknown keys.
Expected<DetectorConfig> load_detect_config(config::ConfigReader& reader, const std::string& prefix);

}  // namespace usvt::detect
