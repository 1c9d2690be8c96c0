#include "usvt/track/config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace usvt::track {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool unit_interval(double v) {
  return std::isfinite(v) && v >= 0.0 && v <= 1.0;
}

void validate_byte(config::Section& p, const ByteTrackConfig& c, const std::string& at) {
  p.require(unit_interval(c.high_thresh), at + ".high_thresh", "must be in [0, 1]");
  p.require(unit_interval(c.low_thresh) && c.low_thresh <= c.high_thresh, at + ".low_thresh",
            "must be in [0, high_thresh]");
  p.require(std::isfinite(c.new_track_thresh), at + ".new_track_thresh", "must be finite");
  p.require(c.match_thresh > 0.0 && c.match_thresh < 1.0, at + ".match_thresh", "must be in (0, 1)");
  p.require(c.second_match_thresh > 0.0 && c.second_match_thresh < 1.0, at + ".second_match_thresh",
            "must be in (0, 1)");
  p.require(c.unconfirmed_match_thresh > 0.0 && c.unconfirmed_match_thresh < 1.0,
            at + ".unconfirmed_match_thresh", "must be in (0, 1)");
  p.require(unit_interval(c.duplicate_iou_distance), at + ".duplicate_iou_distance", "must be in [0, 1]");
  p.require(c.track_buffer_frames >= 0, at + ".track_buffer_frames", "must be >= 0");
  p.require(c.frame_rate_hz > 0.0 && std::isfinite(c.frame_rate_hz), at + ".frame_rate_hz", "must be > 0");
  p.require(std::isfinite(c.track_buffer_s) && c.track_buffer_s >= 0.0, at + ".track_buffer_s",
            "must be >= 0");
}

void validate_sort(config::Section& p, const OcSortConfig& c, const std::string& at) {
  p.require(unit_interval(c.det_thresh), at + ".det_thresh", "must be in [0, 1]");
  p.require(unit_interval(c.low_thresh) && c.low_thresh <= c.det_thresh, at + ".low_thresh",
            "must be in [0, det_thresh]");
  p.require(c.max_age_frames >= 0, at + ".max_age_frames", "must be >= 0");
  p.require(c.min_hits >= 0, at + ".min_hits", "must be >= 0");
  p.require(c.iou_thresh > 0.0 && c.iou_thresh < 1.0, at + ".iou_thresh", "must be in (0, 1)");
  p.require(c.delta_t >= 1, at + ".delta_t", "must be >= 1");
  p.require(std::isfinite(c.inertia) && c.inertia >= 0.0, at + ".inertia", "must be >= 0");
  p.require(c.dense_assignment_max_cells >= 0, at + ".dense_assignment_max_cells", "must be >= 0");
  p.require(c.frame_rate_hz > 0.0 && std::isfinite(c.frame_rate_hz), at + ".frame_rate_hz", "must be > 0");
  p.require(std::isfinite(c.max_age_s) && c.max_age_s >= 0.0, at + ".max_age_s", "must be >= 0");
}

void read_byte(config::Section& r, ByteTrackConfig& c, const std::string& at) {
  c.high_thresh = r.optional<double>(at + ".high_thresh", c.high_thresh);
  c.low_thresh = r.optional<double>(at + ".low_thresh", c.low_thresh);
  c.new_track_thresh = r.optional<double>(at + ".new_track_thresh", c.new_track_thresh);
  c.match_thresh = r.optional<double>(at + ".match_thresh", c.match_thresh);
  c.second_match_thresh = r.optional<double>(at + ".second_match_thresh", c.second_match_thresh);
  c.unconfirmed_match_thresh =
      r.optional<double>(at + ".unconfirmed_match_thresh", c.unconfirmed_match_thresh);
  c.duplicate_iou_distance = r.optional<double>(at + ".duplicate_iou_distance", c.duplicate_iou_distance);
  c.track_buffer_frames = r.optional<int>(at + ".track_buffer_frames", c.track_buffer_frames);
  // Older files give the buffer in frames only: its time is buffer / 30 s, as ByteTrack scales it.
  if (r.has(at + ".track_buffer_frames") && !r.has(at + ".track_buffer_s"))
    c.track_buffer_s = c.track_buffer_frames / 30.0;
  c.track_buffer_s = r.optional<double>(at + ".track_buffer_s", c.track_buffer_s);
  c.frame_rate_hz = r.optional<double>(at + ".frame_rate_hz", c.frame_rate_hz);
  c.fuse_score = r.optional<bool>(at + ".fuse_score", c.fuse_score);
}

void read_sort(config::Section& r, OcSortConfig& c, const std::string& at) {
  c.det_thresh = r.optional<double>(at + ".det_thresh", c.det_thresh);
  c.low_thresh = r.optional<double>(at + ".low_thresh", c.low_thresh);
  c.max_age_frames = r.optional<int>(at + ".max_age_frames", c.max_age_frames);
  c.min_hits = r.optional<int>(at + ".min_hits", c.min_hits);
  c.iou_thresh = r.optional<double>(at + ".iou_thresh", c.iou_thresh);
  c.delta_t = r.optional<int>(at + ".delta_t", c.delta_t);
  c.inertia = r.optional<double>(at + ".inertia", c.inertia);
  c.use_byte = r.optional<bool>(at + ".use_byte", c.use_byte);
  c.frame_rate_hz = r.optional<double>(at + ".frame_rate_hz", c.frame_rate_hz);
  c.dense_assignment_max_cells =
      r.optional<long long>(at + ".dense_assignment_max_cells", c.dense_assignment_max_cells);
  if (r.has(at + ".max_age_frames") && !r.has(at + ".max_age_s"))
    c.max_age_s = c.max_age_frames / c.frame_rate_hz;
  c.max_age_s = r.optional<double>(at + ".max_age_s", c.max_age_s);
}

}  // namespace

const char* to_string(TrackerKind kind) {
  switch (kind) {
    case TrackerKind::kByteTrack:
      return "bytetrack";
    case TrackerKind::kOcSort:
      return "ocsort";
    case TrackerKind::kBotSort:
      return "botsort";
    case TrackerKind::kHybridSort:
      return "hybridsort";
  }
  return "unknown";
}

const char* to_string(Preset preset) {
  return preset == Preset::kReference ? "reference" : "usvtrack";
}

const char* to_string(TimeBase base) {
  return base == TimeBase::kSeconds ? "seconds" : "frames";
}

std::optional<TimeBase> time_base_from_string(const std::string& text) {
  const std::string t = lower(text);
  if (t == "frames") return TimeBase::kFrames;
  if (t == "seconds") return TimeBase::kSeconds;
  return std::nullopt;
}

const char* to_string(CmcMode mode) {
  switch (mode) {
    case CmcMode::kOff:
      return "off";
    case CmcMode::kImage:
      return "image";
    case CmcMode::kImu:
      return "imu";
    case CmcMode::kImageThenImu:
      return "image_then_imu";
  }
  return "?";
}

std::optional<CmcMode> cmc_mode_from_string(const std::string& text) {
  const std::string t = lower(text);
  if (t == "off") return CmcMode::kOff;
  if (t == "image") return CmcMode::kImage;
  if (t == "imu") return CmcMode::kImu;
  if (t == "image_then_imu") return CmcMode::kImageThenImu;
  return std::nullopt;
}

std::optional<TrackerKind> tracker_kind_from_string(const std::string& text) {
  const std::string t = lower(text);
  if (t == "bytetrack" || t == "byte") return TrackerKind::kByteTrack;
  if (t == "ocsort" || t == "oc-sort" || t == "oc_sort") return TrackerKind::kOcSort;
  if (t == "botsort" || t == "bot-sort" || t == "bot_sort") return TrackerKind::kBotSort;
  if (t == "hybridsort" || t == "hybrid-sort" || t == "hybrid_sort") return TrackerKind::kHybridSort;
  return std::nullopt;
}

std::optional<Preset> preset_from_string(const std::string& text) {
  const std::string t = lower(text);
  if (t == "usvtrack" || t == "paper") return Preset::kUsvtrack;
  if (t == "reference") return Preset::kReference;
  return std::nullopt;
}

TrackerConfig make_preset(TrackerKind kind, Preset preset) {
  TrackerConfig c;
  c.kind = kind;
  // Reference defaults (the struct defaults), with ByteTrack's new-track threshold computed as its code does.
  c.bytetrack.high_thresh = 0.5;
  c.bytetrack.new_track_thresh = c.bytetrack.high_thresh + 0.1;
  if (preset == Preset::kUsvtrack) {
    for (ByteTrackConfig* b : {&c.bytetrack, &c.botsort.base}) {
      b->high_thresh = 0.5;
      b->low_thresh = 0.1;
      b->new_track_thresh = 0.2;
      b->track_buffer_frames = 100;
      b->track_buffer_s = 100.0 / 30.0;
    }
    for (OcSortConfig* s : {&c.ocsort, &c.hybridsort.base}) {
      s->det_thresh = 0.5;
      s->low_thresh = 0.1;
      s->max_age_frames = 100;
      s->max_age_s = 100.0 / 30.0;
      s->use_byte = true;
      // Not bound to reference parity: always solve per connected component (docs/tracking.md).
      s->dense_assignment_max_cells = 0;
    }
    c.per_class = true;
    c.time_base = TimeBase::kSeconds;
  }
  return c;
}

namespace {

void validate_fusion(config::Section& p, const FusionConfig& f) {
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  p.require(non_negative(f.coast_max_s), "fusion.coast_max_s", "must be >= 0");
  p.require(non_negative(f.radar_gap_s), "fusion.radar_gap_s", "must be >= 0");
  p.require(non_negative(f.image_gate), "fusion.image_gate", "must be >= 0");
  p.require(non_negative(f.image_gate_pad_px), "fusion.image_gate_pad_px", "must be >= 0");
  p.require(non_negative(f.range_gate_m), "fusion.range_gate_m", "must be >= 0");
  p.require(non_negative(f.range_gate_frac), "fusion.range_gate_frac", "must be >= 0");
  p.require(non_negative(f.range_gate_rate_mps), "fusion.range_gate_rate_mps", "must be >= 0");
  p.require(std::isfinite(f.relaxed_max_size_ratio) && f.relaxed_max_size_ratio >= 1.0,
            "fusion.relaxed_max_size_ratio", "must be >= 1");
  p.require(std::isfinite(f.relaxed_offset_gate) && f.relaxed_offset_gate >= 0.0,
            "fusion.relaxed_offset_gate", "must be >= 0");
  p.require(std::isfinite(f.relaxed_shared_s) && f.relaxed_shared_s >= 0.0, "fusion.relaxed_shared_s",
            "must be >= 0");
  p.require(unit_interval(f.offset_smoothing) && f.offset_smoothing > 0.0, "fusion.offset_smoothing",
            "must be in (0, 1]");
  p.require(non_negative(f.accel_noise_mps2) && f.accel_noise_mps2 > 0.0, "fusion.accel_noise_mps2",
            "must be > 0");
  p.require(non_negative(f.centroid_noise_m) && f.centroid_noise_m > 0.0, "fusion.centroid_noise_m",
            "must be > 0");
  p.require(non_negative(f.centroid_noise_frac), "fusion.centroid_noise_frac", "must be >= 0");
  p.require(unit_interval(f.radar_birth_min_score), "fusion.radar_birth_min_score", "must be in [0, 1]");
  p.require(non_negative(f.centroid_bias_m), "fusion.centroid_bias_m", "must be >= 0");
  p.require(non_negative(f.centroid_bias_frac), "fusion.centroid_bias_frac", "must be >= 0");
  p.require(non_negative(f.position_gate_chi2) && f.position_gate_chi2 > 0.0, "fusion.position_gate_chi2",
            "must be > 0");
  p.require(f.position_reset_misses >= 1, "fusion.position_reset_misses", "must be >= 1");
  p.require(non_negative(f.coast_hidden_max_s), "fusion.coast_hidden_max_s", "must be >= 0");
  p.require(unit_interval(f.refind_min_iou), "fusion.refind_min_iou", "must be in [0, 1]");
  p.require(unit_interval(f.coast_hold_iou), "fusion.coast_hold_iou", "must be in [0, 1]");
  p.require(non_negative(f.revive_max_s), "fusion.revive_max_s", "must be >= 0");
  p.require(non_negative(f.height_gate_m), "fusion.height_gate_m", "must be >= 0");
  p.require(non_negative(f.height_gate_frac), "fusion.height_gate_frac", "must be >= 0");
  p.require(non_negative(f.revive_gate_chi2) && f.revive_gate_chi2 > 0.0, "fusion.revive_gate_chi2",
            "must be > 0");
}

void read_fusion(config::Section& r, FusionConfig& f, const std::string& at) {
  f.enabled = r.optional<bool>(at + ".enabled", f.enabled);
  f.range_gate = r.optional<bool>(at + ".range_gate", f.range_gate);
  f.relaxed = r.optional<bool>(at + ".relaxed", f.relaxed);
  f.coast = r.optional<bool>(at + ".coast", f.coast);
  f.radar_births = r.optional<bool>(at + ".radar_births", f.radar_births);
  f.radar_birth_min_score = r.optional<double>(at + ".radar_birth_min_score", f.radar_birth_min_score);
  f.coast_without_radar = r.optional<bool>(at + ".coast_without_radar", f.coast_without_radar);
  f.coast_max_s = r.optional<double>(at + ".coast_max_s", f.coast_max_s);
  f.radar_gap_s = r.optional<double>(at + ".radar_gap_s", f.radar_gap_s);
  f.image_gate = r.optional<double>(at + ".image_gate", f.image_gate);
  f.image_gate_pad_px = r.optional<double>(at + ".image_gate_pad_px", f.image_gate_pad_px);
  f.range_gate_m = r.optional<double>(at + ".range_gate_m", f.range_gate_m);
  f.range_gate_frac = r.optional<double>(at + ".range_gate_frac", f.range_gate_frac);
  f.range_gate_rate_mps = r.optional<double>(at + ".range_gate_rate_mps", f.range_gate_rate_mps);
  f.relaxed_max_size_ratio = r.optional<double>(at + ".relaxed_max_size_ratio", f.relaxed_max_size_ratio);
  f.relaxed_offset_gate = r.optional<double>(at + ".relaxed_offset_gate", f.relaxed_offset_gate);
  f.relaxed_shared_s = r.optional<double>(at + ".relaxed_shared_s", f.relaxed_shared_s);
  f.shared_hold = r.optional<bool>(at + ".shared_hold", f.shared_hold);
  f.offset_smoothing = r.optional<double>(at + ".offset_smoothing", f.offset_smoothing);
  f.min_point_count = r.optional<unsigned>(at + ".min_point_count", f.min_point_count);
  f.accel_noise_mps2 = r.optional<double>(at + ".accel_noise_mps2", f.accel_noise_mps2);
  f.centroid_noise_m = r.optional<double>(at + ".centroid_noise_m", f.centroid_noise_m);
  f.centroid_noise_frac = r.optional<double>(at + ".centroid_noise_frac", f.centroid_noise_frac);
  f.centroid_bias_m = r.optional<double>(at + ".centroid_bias_m", f.centroid_bias_m);
  f.centroid_bias_frac = r.optional<double>(at + ".centroid_bias_frac", f.centroid_bias_frac);
  f.position_gate_chi2 = r.optional<double>(at + ".position_gate_chi2", f.position_gate_chi2);
  f.position_reset_misses = r.optional<unsigned>(at + ".position_reset_misses", f.position_reset_misses);
  f.position_gate = r.optional<bool>(at + ".position_gate", f.position_gate);
  f.coast_min_updates = r.optional<unsigned>(at + ".coast_min_updates", f.coast_min_updates);
  f.coast_hidden_max_s = r.optional<double>(at + ".coast_hidden_max_s", f.coast_hidden_max_s);
  f.refind_min_iou = r.optional<double>(at + ".refind_min_iou", f.refind_min_iou);
  f.coast_hold_iou = r.optional<double>(at + ".coast_hold_iou", f.coast_hold_iou);
  f.detections_first = r.optional<bool>(at + ".detections_first", f.detections_first);
  f.revive_max_s = r.optional<double>(at + ".revive_max_s", f.revive_max_s);
  f.revive_gate_chi2 = r.optional<double>(at + ".revive_gate_chi2", f.revive_gate_chi2);
  f.height_gate_m = r.optional<double>(at + ".height_gate_m", f.height_gate_m);
  f.height_gate_frac = r.optional<double>(at + ".height_gate_frac", f.height_gate_frac);
}

}  // namespace

bool apply_rcm_mode(TrackerConfig& config, const std::string& mode) {
  if (mode == "config") return true;
  if (mode != "on" && mode != "off" && mode != "fusion") return false;
  config.rcm.enabled = mode != "off";
  config.fusion.enabled = mode == "fusion";
  return true;
}

const char* rcm_mode_name(const TrackerConfig& config) {
  if (config.fusion.enabled) return config.rcm.enabled ? "fusion" : "fusion without RCM";
  return config.rcm.enabled ? "on" : "off";
}

namespace {

// Every rule of validate(), each problem recorded at its key under the section.
void check_tracker(config::Section& p, const TrackerConfig& c) {
  validate_byte(p, c.bytetrack, "bytetrack");
  validate_byte(p, c.botsort.base, "botsort");
  validate_sort(p, c.ocsort, "ocsort");
  validate_sort(p, c.hybridsort.base, "hybridsort");
  p.require(std::isfinite(c.hybridsort.tcm_first_weight) && c.hybridsort.tcm_first_weight >= 0.0,
            "hybridsort.tcm_first_weight", "must be >= 0");
  p.require(std::isfinite(c.hybridsort.tcm_byte_weight) && c.hybridsort.tcm_byte_weight >= 0.0,
            "hybridsort.tcm_byte_weight", "must be >= 0");
  p.require(c.max_lost_tracks >= 1, "max_lost_tracks", "must be >= 1");
  p.require(c.max_tracks >= 1, "max_tracks", "must be >= 1");
  p.require(c.max_classes >= 1, "max_classes", "must be >= 1");
  const RcmConfig& r = c.rcm;
  p.require(unit_interval(r.theta_rcm), "rcm.theta_rcm", "must be in [0, 1]");
  p.require(unit_interval(r.theta_iou), "rcm.theta_iou", "must be in [0, 1]");
  p.require(unit_interval(r.alpha), "rcm.alpha", "must be in [0, 1]");
  p.require(std::isfinite(r.lambda) && r.lambda > 0.0, "rcm.lambda", "must be > 0");
  p.require(unit_interval(r.missing_radar_distance), "rcm.missing_radar_distance", "must be in [0, 1]");
  p.require(r.assignment_thresh > 0.0 && r.assignment_thresh < 1.0, "rcm.assignment_thresh",
            "must be in (0, 1)");
  p.require(std::isfinite(r.velocity_process_noise_mps) && r.velocity_process_noise_mps >= 0.0,
            "rcm.velocity_process_noise_mps", "must be >= 0");
  p.require(std::isfinite(r.min_velocity_std_mps) && r.min_velocity_std_mps > 0.0, "rcm.min_velocity_std_mps",
            "must be > 0");
  p.require(r.radar_state_max_age_frames >= 0, "rcm.radar_state_max_age_frames", "must be >= 0");
  p.require(std::isfinite(r.radar_state_max_age_s) && r.radar_state_max_age_s >= 0.0,
            "rcm.radar_state_max_age_s", "must be >= 0");
  p.require(std::isfinite(r.radial_init_std_mps) && r.radial_init_std_mps > 0.0, "rcm.radial_init_std_mps",
            "must be > 0");
  p.require(std::isfinite(r.radar_gate_probability) && r.radar_gate_probability >= 0.0 &&
                r.radar_gate_probability < 1.0,
            "rcm.radar_gate_probability", "must be in [0, 1)");
  p.require(unit_interval(r.stage1_gate), "rcm.stage1_gate", "must be in [0, 1]");
  p.require(r.keepalive_max_frames >= 0, "rcm.keepalive_max_frames", "must be >= 0");
  p.require(unit_interval(r.keepalive_min_iou), "rcm.keepalive_min_iou", "must be in [0, 1]");
  validate_fusion(p, c.fusion);
  p.require(std::isfinite(c.cmc.radar_yaw_in_body_deg), "cmc.radar_yaw_in_body_deg", "must be finite");
  p.require(std::isfinite(c.cmc.max_rotation_deg) && c.cmc.max_rotation_deg > 0.0, "cmc.max_rotation_deg",
            "must be > 0");
}

void read_rcm(config::Section& r, RcmConfig& m) {
  const std::string at = "rcm";
  m.enabled = r.optional<bool>(at + ".enabled", m.enabled);
  m.theta_rcm = r.optional<double>(at + ".theta_rcm", m.theta_rcm);
  m.theta_iou = r.optional<double>(at + ".theta_iou", m.theta_iou);
  m.alpha = r.optional<double>(at + ".alpha", m.alpha);
  m.lambda = r.optional<double>(at + ".lambda", m.lambda);
  m.missing_radar_distance = r.optional<double>(at + ".missing_radar_distance", m.missing_radar_distance);
  m.assignment_thresh = r.optional<double>(at + ".assignment_thresh", m.assignment_thresh);
  m.min_point_count = r.optional<unsigned>(at + ".min_point_count", m.min_point_count);
  m.velocity_process_noise_mps =
      r.optional<double>(at + ".velocity_process_noise_mps", m.velocity_process_noise_mps);
  m.min_velocity_std_mps = r.optional<double>(at + ".min_velocity_std_mps", m.min_velocity_std_mps);
  m.radar_state_max_age_frames =
      r.optional<int>(at + ".radar_state_max_age_frames", m.radar_state_max_age_frames);
  if (r.has(at + ".radar_state_max_age_frames") && !r.has(at + ".radar_state_max_age_s"))
    m.radar_state_max_age_s = m.radar_state_max_age_frames / 30.0;
  m.radar_state_max_age_s = r.optional<double>(at + ".radar_state_max_age_s", m.radar_state_max_age_s);
  m.radial_evidence = r.optional<bool>(at + ".radial_evidence", m.radial_evidence);
  m.radial_init_std_mps = r.optional<double>(at + ".radial_init_std_mps", m.radial_init_std_mps);
  m.radar_gate_probability = r.optional<double>(at + ".radar_gate_probability", m.radar_gate_probability);
  m.stage1_radar_gate = r.optional<bool>(at + ".stage1_radar_gate", m.stage1_radar_gate);
  m.stage1_gate = r.optional<double>(at + ".stage1_gate", m.stage1_gate);
  m.radar_keepalive = r.optional<bool>(at + ".radar_keepalive", m.radar_keepalive);
  m.keepalive_max_frames = r.optional<int>(at + ".keepalive_max_frames", m.keepalive_max_frames);
  m.keepalive_min_iou = r.optional<double>(at + ".keepalive_min_iou", m.keepalive_min_iou);
}

void read_cmc(config::Section& r, CmcConfig& cmc) {
  const std::string mode_name = r.optional<std::string>("cmc.mode", std::string(to_string(cmc.mode)));
  if (auto mode = cmc_mode_from_string(mode_name)) {
    cmc.mode = *mode;
  } else {
    r.reject("cmc.mode", "unknown mode '" + mode_name + "' (off, image, imu, image_then_imu)");
  }
  cmc.radar_yaw_in_body_deg = r.optional<double>("cmc.radar_yaw_in_body_deg", cmc.radar_yaw_in_body_deg);
  cmc.max_rotation_deg = r.optional<double>("cmc.max_rotation_deg", cmc.max_rotation_deg);
}

}  // namespace

Status validate(const TrackerConfig& c) {
  auto reader = config::ConfigReader::from_string("{}", "tracker configuration");
  if (!reader) return reader.status();
  config::Section section(*reader, "");
  check_tracker(section, c);
  return section.status();
}

TrackerConfig load_tracker_config(config::ConfigReader& reader, const std::string& prefix) {
  config::Section r(reader, prefix);
  const std::string name = r.required<std::string>("tracker");
  TrackerKind kind = TrackerKind::kByteTrack;
  if (auto k = tracker_kind_from_string(name)) {
    kind = *k;
  } else if (!name.empty()) {
    r.reject("tracker", "unknown tracker '" + name + "' (bytetrack, ocsort, botsort, hybridsort)");
  }
  const std::string preset_name = r.optional<std::string>("preset", std::string("usvtrack"));
  Preset preset = Preset::kUsvtrack;
  if (auto p = preset_from_string(preset_name)) {
    preset = *p;
  } else {
    r.reject("preset", "unknown preset '" + preset_name + "' (usvtrack, reference)");
  }
  TrackerConfig c = make_preset(kind, preset);
  c.per_class = r.optional<bool>("per_class", c.per_class);
  const std::string base_name = r.optional<std::string>("time_base", std::string(to_string(c.time_base)));
  if (auto b = time_base_from_string(base_name)) {
    c.time_base = *b;
  } else {
    r.reject("time_base", "unknown time base '" + base_name + "' (frames, seconds)");
  }
  c.max_lost_tracks = r.optional<int>("max_lost_tracks", c.max_lost_tracks);
  c.max_tracks = r.optional<int>("max_tracks", c.max_tracks);
  c.max_classes = r.optional<int>("max_classes", c.max_classes);
  read_byte(r, c.bytetrack, "bytetrack");
  read_byte(r, c.botsort.base, "botsort");
  c.botsort.camera_motion_compensation =
      r.optional<bool>("botsort.camera_motion_compensation", c.botsort.camera_motion_compensation);
  read_sort(r, c.ocsort, "ocsort");
  read_sort(r, c.hybridsort.base, "hybridsort");
  c.hybridsort.tcm_first_weight =
      r.optional<double>("hybridsort.tcm_first_weight", c.hybridsort.tcm_first_weight);
  c.hybridsort.tcm_byte_weight =
      r.optional<double>("hybridsort.tcm_byte_weight", c.hybridsort.tcm_byte_weight);
  c.hybridsort.height_modulated_iou =
      r.optional<bool>("hybridsort.height_modulated_iou", c.hybridsort.height_modulated_iou);
  read_rcm(r, c.rcm);
  read_fusion(r, c.fusion, "fusion");
  read_cmc(r, c.cmc);
  check_tracker(r, c);
  return c;
}

}  // namespace usvt::track
