#pragma once
// Typed configuration of the trackers, the presets and the YAML loader.
//
// Presets:
//   reference  each tracker's own published defaults (ByteTrack demo: 0.5 / 0.1 / new 0.6 / buffer 30 / match
//   0.8;
//              OC-SORT utils/args.py: det 0.6, max_age 30, min_hits 3, IoU 0.3, delta_t 3, inertia 0.2, no
//              BYTE; BoT-SORT: 0.6 / 0.1 / new 0.7 / 30 / 0.8; Hybrid-SORT: det 0.6, IoU 0.25, inertia 0.05,
//              BYTE on)
//   usvtrack   the USVTrack paper's settings for every tracker: high 0.5, low 0.1, new track 0.2, buffer 100
//              frames, BYTE stage on for the SORT family (it is the stage RCM replaces).

#include <cstdint>
#include <optional>
#include <string>

#include "usvt/common/config.hpp"
#include "usvt/common/status.hpp"

namespace usvt::track {

enum class TrackerKind { kByteTrack, kOcSort, kBotSort, kHybridSort };
enum class Preset { kUsvtrack, kReference };
// frames: one update() is one frame, lifetimes count update() calls (the references). seconds: the clock runs
// on the sensor stamps in nominal frames of frame_rate_hz (skipped frames advance it, the Kalman filters
// predict across them) and lifetimes are the *_s keys.
enum class TimeBase { kFrames, kSeconds };

const char* to_string(TrackerKind kind);
const char* to_string(Preset preset);
const char* to_string(TimeBase base);
std::optional<TimeBase> time_base_from_string(const std::string& text);
// "bytetrack", "ocsort", "botsort", "hybridsort" (also "byte", "oc-sort", "bot-sort", "hybrid-sort").
std::optional<TrackerKind> tracker_kind_from_string(const std::string& text);
std::optional<Preset> preset_from_string(const std::string& text);

// Two-stage trackers of the ByteTrack family (ByteTrack, BoT-SORT).
struct ByteTrackConfig {
  double high_thresh = 0.5;               // first association: score > high
  double low_thresh = 0.1;                // second association: low < score < high
  double new_track_thresh = 0.6;          // a new track needs score >= this
  double match_thresh = 0.8;              // first stage cost limit (fused IoU distance)
  double second_match_thresh = 0.5;       // second stage cost limit (IoU distance), when RCM is off
  double unconfirmed_match_thresh = 0.7;  // unconfirmed tracks vs remaining high detections
  double duplicate_iou_distance = 0.15;   // tracked/lost pairs closer than this are duplicates
  int track_buffer_frames = 30;           // lost tracks are kept int(frame_rate / 30 * buffer) frames
  double frame_rate_hz = 30.0;
  bool fuse_score = true;       // first/unconfirmed cost 1 - IoU * score
  double track_buffer_s = 1.0;  // time base seconds: lost tracks are kept this long
};

struct BotSortConfig {
  ByteTrackConfig base{0.6, 0.1, 0.7, 0.8, 0.5, 0.7, 0.15, 30, 30.0, true, 1.0};
  bool camera_motion_compensation = true;  // apply GlobalMotion to predicted means and covariances
};

// SORT family (OC-SORT, Hybrid-SORT).
struct OcSortConfig {
  double det_thresh = 0.6;  // first association and new tracks: score > det_thresh
  double low_thresh = 0.1;  // BYTE stage: low < score < det_thresh
  int max_age_frames = 30;  // removed when time since update > max_age
  int min_hits = 3;         // output after this many consecutive hits (or in the first min_hits frames)
  double iou_thresh = 0.3;
  int delta_t = 3;              // observation age for the velocity direction
  double inertia = 0.2;         // weight of the velocity direction consistency
  bool use_byte = false;        // BYTE association of low detections (the stage RCM replaces)
  double frame_rate_hz = 30.0;  // only to report velocities per second
  // First association solved densely (exactly as the reference) up to this many det x track cells, per
  // connected component of overlapping pairs above it (docs/tracking.md).
  long long dense_assignment_max_cells = 40000;
  double max_age_s = 1.0;  // time base seconds: removed when not updated for longer than this
};

struct HybridSortConfig {
  OcSortConfig base{0.6, 0.1, 30, 3, 0.25, 3, 0.05, true, 30.0, 40000, 1.0};
  double tcm_first_weight = 1.0;  // confidence-difference cost weight, first association
  double tcm_byte_weight = 1.0;   // confidence-difference cost weight, BYTE association
  bool height_modulated_iou = true;
};

// Radar-camera matching (docs/rcm.md).
struct RcmConfig {
  bool enabled = false;                     // replace the second association's cost with RCM
  double theta_rcm = 0.5;                   // gate on the normalised radar distance
  double theta_iou = 0.5;                   // gate on the IoU distance
  double alpha = 0.7;                       // weight of the radar term
  double lambda = 1.2;                      // D̂ = 1 - exp(-lambda D)
  double missing_radar_distance = 0.5;      // D̂ used when the track or the detection has no radar evidence
  double assignment_thresh = 0.5;           // pairs with C > this are never matched
  unsigned min_point_count = 1;             // clusters with fewer points give no evidence
  double velocity_process_noise_mps = 0.5;  // per-frame random walk std of the track's radar velocity [m/s]
  double min_velocity_std_mps = 0.27;       // floor of a cluster's velocity std (radar resolution) [m/s]
  int radar_state_max_age_frames = 15;      // a radar state not refreshed for longer is forgotten
  double radar_state_max_age_s = 0.5;       // the same in time base seconds
  // Clusters whose 2-D velocity fit is ill-conditioned give 1-D evidence from their mean radial velocity.
  bool radial_evidence = true;
  double radial_init_std_mps = 3.0;  // tangential std of a radar state started from radial evidence only
  // D_radar scaled so that D̂ = theta_rcm at this chi-square probability (0: unscaled Mahalanobis distance).
  double radar_gate_probability = 0.99;
  // Beyond the paper, off by default.
  bool stage1_radar_gate = false;  // forbid first-stage pairs whose D̂_radar > stage1_gate
  double stage1_gate = 0.9;
  bool radar_keepalive = false;    // unmatched tracks with a consistent cluster stay alive
  int keepalive_max_frames = 30;   // at most this many consecutive radar-only frames
  double keepalive_min_iou = 0.1;  // cluster image box vs predicted box
};

// Radar-camera fusion beyond the paper (docs/fusion.md), used by every tracker family when `enabled`
// (`--rcm fusion`). Times are seconds, converted to steps of the tracker clock at its frame_rate_hz.
struct FusionConfig {
  bool enabled = false;
  bool range_gate = false;    // stage 1: no pair whose detection's cluster lies at another range (not kept)
  bool relaxed = true;        // unmatched tracks re-find their detection through their cluster
  bool coast = true;          // unmatched tracks coast on their cluster, boxes output
  bool radar_births = false;  // low detections backed by an unclaimed cluster confirm and start tracks
  double radar_birth_min_score = 0.2;
  bool coast_without_radar = false;  // ablation control: coast on the prediction alone, no cluster needed
  double coast_max_s = 2.0;          // at most this long since the last camera update
  double coast_hidden_max_s = 5.0;   // then kept on the radar without output up to this long (0: off)
  double radar_gap_s = 0.1;          // a coasting track is held on its prediction between scans this long
  double image_gate = 0.5;           // cluster centre within the predicted box grown by this x its size ...
  double image_gate_pad_px = 24.0;   // ... plus this
  double range_gate_m = 4.0;         // |range - last range| <= range_gate_m + frac x range + rate x dt
  double range_gate_frac = 0.08;
  double range_gate_rate_mps = 2.0;
  double relaxed_max_size_ratio = 1.6;  // relaxed pairs: detection vs predicted box, width and height
  double relaxed_offset_gate = 0.0;     // relaxed pairs: detection vs cluster + offset, x box size (0: off)
  // No relaxed pairs this long after the track's cluster explained two detections at its camera update
  // (adjacent hulls merged); with shared_hold, its coasts are held on the prediction for as long.
  double relaxed_shared_s = 0.5;
  bool shared_hold = true;
  double offset_smoothing = 0.3;  // weight of a new camera-vs-cluster offset sample
  unsigned min_point_count = 2;   // clusters with fewer points anchor nothing
  // World-frame state (docs/fusion.md): a constant-velocity filter on each track's cluster centroids, in ENU
  // with the ego pose (radar frame without). Centroid noise per axis: max(centroid_noise_m, frac x range).
  double accel_noise_mps2 = 0.5;
  double centroid_noise_m = 1.5;
  double centroid_noise_frac = 0.03;
  // The stated position_std_m adds what the filter cannot average away: a centroid sits on the hull faces the
  // radar sees, max(centroid_bias_m, frac x range) from the hull centre (chosen on train splits).
  double centroid_bias_m = 2.0;
  double centroid_bias_frac = 0.035;
  double position_gate_chi2 = 9.21;  // a cluster farther than this (squared Mahalanobis, 2 dof) is an outlier
  unsigned position_reset_misses = 3;  // that many outliers in a row restart the filter on the new cluster
  bool position_gate = true;           // coasting only on clusters inside the gate
  unsigned coast_min_updates = 2;      // coasting / relaxed pairs only for tracks whose filter took this many
  double refind_min_iou = 0.1;         // coasting tracks re-find left-over detections at this IoU (0: off)
  // A coast whose cluster box overlaps the prediction at an IoU below this is not applied: the track holds on
  // its prediction (the cluster is likely another object's, and a box dragged onto it misses the re-find).
  // 0: off (chosen on train splits).
  double coast_hold_iou = 0.2;
  bool detections_first = true;  // clusters behind left-over detections are matched before the others
  // Height gate (docs/fusion.md): coasting, relaxed pairs and revivals take no cluster whose centroid height
  // differs from the one at the track's last camera update by more than max(height_gate_m, frac x range)
  // (a bridge deck above a boat, a multipath mirror below the water). 0: off.
  double height_gate_m = 0.0;
  double height_gate_frac = 0.03;
  // Radar revival (docs/fusion.md): a new detection whose cluster lies inside a lost track's world-filter
  // gate (ENU only, revive_gate_chi2) revives that track instead of starting one, when the track's last
  // cluster is at most revive_max_s old (0: off) and the cluster is inside no other lost track's gate
  // (chosen on train splits).
  double revive_max_s = 10.0;
  double revive_gate_chi2 = 9.21;
};

// Camera-motion compensation source (docs/tracking.md, "Camera-motion compensation"). Only BoT-SORT applies
// the motion (botsort.camera_motion_compensation); the choice is made by CameraMotionSelector (cmc.hpp).
//   off             no compensation
//   image           the detector's image-based estimate as published (the default, unchanged behaviour)
//   imu             the ego attitude change between frames mapped through the calibration
//   image_then_imu  the image estimate, the IMU one when the image estimate is invalid (featureless frames)
enum class CmcMode { kOff, kImage, kImu, kImageThenImu };
const char* to_string(CmcMode mode);
std::optional<CmcMode> cmc_mode_from_string(const std::string& text);

struct CmcConfig {
  CmcMode mode = CmcMode::kImage;
  double radar_yaw_in_body_deg = 0.0;  // as sync.radar.yaw_in_body_deg: radar x axis vs body forward, ccw
  // An attitude change larger than this between two frames is taken as an IMU glitch: no IMU estimate.
  double max_rotation_deg = 10.0;
};

struct TrackerConfig {
  TrackerKind kind = TrackerKind::kByteTrack;
  bool per_class = false;  // one tracker per class, classes never mixed
  TimeBase time_base = TimeBase::kFrames;
  // Memory bounds for days of running (large enough never to change a reference-mode output).
  int max_lost_tracks = 10000;  // ByteTrack family: beyond it the longest-lost tracks are removed
  int max_tracks = 10000;       // SORT family: beyond it the longest-unmatched tracks are removed
  int max_classes = 64;         // per-class mode: sub-trackers; detections of further classes are dropped
  ByteTrackConfig bytetrack;
  BotSortConfig botsort;
  OcSortConfig ocsort;
  HybridSortConfig hybridsort;
  RcmConfig rcm;
  FusionConfig fusion;
  CmcConfig cmc;
};

TrackerConfig make_preset(TrackerKind kind, Preset preset);

// The command lines' --rcm: "off" (camera-only second stage), "on" (the paper's RCM), "fusion" (RCM and the
// fusion of docs/fusion.md), "config" (as configured). False for any other word.
[[nodiscard]] bool apply_rcm_mode(TrackerConfig& config, const std::string& mode);
// "off", "on" or "fusion", as the configuration stands.
const char* rcm_mode_name(const TrackerConfig& config);

// kInvalidArgument naming the field for values out of range.
[[nodiscard]] Status validate(const TrackerConfig& config);

// Reads `<prefix>.tracker` (name), `<prefix>.preset`, then overrides from `<prefix>.per_class`,
// `<prefix>.bytetrack.*`, `<prefix>.botsort.*`, `<prefix>.ocsort.*`, `<prefix>.hybridsort.*`,
// `<prefix>.rcm.*`, `<prefix>.fusion.*`, `<prefix>.cmc.*`. Problems are recorded in the reader (keys named);
// the caller calls reader.finish().
TrackerConfig load_tracker_config(config::ConfigReader& reader, const std::string& prefix = "track");

}  // namespace usvt::track
