#include "usvt/sync/sync_config.hpp"

#include <cmath>

namespace usvt::sync {

namespace {

std::int64_t ms_to_ns(double ms) {
  return static_cast<std::int64_t>(std::llround(ms * 1e6));
}
double ns_to_ms(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-6;
}

}  // namespace

const char* to_string(VelocitySource source) {
  switch (source) {
    case VelocitySource::kGpsSpeed:
      return "gps_speed";
    case VelocitySource::kGpsPosition:
      return "gps_position";
    case VelocitySource::kImu:
      return "imu";
  }
  return "?";
}

SyncConfig read_sync_config(config::ConfigReader& reader, const std::string& prefix) {
  const SyncConfig defaults;
  SyncConfig c;
  const std::string p = prefix.empty() ? std::string() : prefix + ".";
  auto ms = [&](const std::string& key, std::int64_t fallback_ns) {
    return ms_to_ns(reader.optional<double>(p + key, ns_to_ms(fallback_ns)));
  };

  c.radar_period_ns = ms("pairing.radar_period_ms", defaults.radar_period_ns);
  // Default tolerance: half of the configured radar period.
  c.tolerance_ns = ms("pairing.tolerance_ms", c.radar_period_ns / 2);
  const std::string offset_source =
      reader.optional<std::string>(p + "pairing.time_offset_source", "calibration");
  if (offset_source == "calibration") {
    c.use_calibration_time_offset = true;
  } else if (offset_source == "config") {
    c.use_calibration_time_offset = false;
  } else {
    reader.reject(p + "pairing.time_offset_source",
                  "must be 'calibration' or 'config', got '" + offset_source + "'");
  }
  c.radar_time_offset_ns = ms("pairing.radar_time_offset_ms", defaults.radar_time_offset_ns);
  c.live_max_wait_ns = ms("pairing.live_max_wait_ms", defaults.live_max_wait_ns);
  c.live_wait_for_pose = reader.optional<bool>(p + "pairing.live_wait_for_pose", defaults.live_wait_for_pose);
  {
    const std::string pairing = reader.optional<std::string>(
        p + "pairing.live_pairing", defaults.live_causal_radar ? "causal" : "nearest");
    if (pairing == "causal") {
      c.live_causal_radar = true;
    } else if (pairing == "nearest") {
      c.live_causal_radar = false;
    } else {
      reader.reject(p + "pairing.live_pairing", "'" + pairing + "' is not one of nearest, causal");
    }
  }
  c.jump_threshold_ns = ms("pairing.jump_threshold_ms", defaults.jump_threshold_ns);

  c.max_extrapolation_ns = ms("pose.max_extrapolation_ms", defaults.max_extrapolation_ns);
  c.max_interpolation_gap_ns = ms("pose.max_interpolation_gap_ms", defaults.max_interpolation_gap_ns);
  const std::string velocity = reader.optional<std::string>(p + "pose.velocity_source", "gps_speed");
  if (velocity == "gps_speed") {
    c.velocity_source = VelocitySource::kGpsSpeed;
  } else if (velocity == "gps_position") {
    c.velocity_source = VelocitySource::kGpsPosition;
  } else if (velocity == "imu") {
    c.velocity_source = VelocitySource::kImu;
  } else {
    reader.reject(p + "pose.velocity_source",
                  "must be gps_speed, gps_position or imu, got '" + velocity + "'");
  }
  c.gps_velocity_window_ns = ms("pose.gps_velocity_window_ms", defaults.gps_velocity_window_ns);

  c.compensate_doppler = reader.optional<bool>(p + "radar.compensate_doppler", defaults.compensate_doppler);
  c.radar_yaw_in_body_deg =
      reader.optional<double>(p + "radar.yaw_in_body_deg", defaults.radar_yaw_in_body_deg);
  c.project_points = reader.optional<bool>(p + "radar.project_points", defaults.project_points);

  c.max_pending_frames =
      reader.optional<unsigned>(p + "buffers.max_pending_frames", defaults.max_pending_frames);
  c.max_radar_scans = reader.optional<unsigned>(p + "buffers.max_radar_scans", defaults.max_radar_scans);
  c.max_pose_samples = reader.optional<unsigned>(p + "buffers.max_pose_samples", defaults.max_pose_samples);

  auto positive = [&](const std::string& key, std::int64_t value) {
    if (value <= 0) reader.reject(p + key, "must be > 0");
  };
  positive("pairing.radar_period_ms", c.radar_period_ns);
  positive("pairing.tolerance_ms", c.tolerance_ns);
  positive("pairing.live_max_wait_ms", c.live_max_wait_ns);
  positive("pairing.jump_threshold_ms", c.jump_threshold_ns);
  positive("pose.max_interpolation_gap_ms", c.max_interpolation_gap_ns);
  positive("pose.gps_velocity_window_ms", c.gps_velocity_window_ns);
  if (c.max_extrapolation_ns < 0) reader.reject(p + "pose.max_extrapolation_ms", "must be >= 0");
  if (c.max_pending_frames == 0) reader.reject(p + "buffers.max_pending_frames", "must be > 0");
  if (c.max_radar_scans < 2) reader.reject(p + "buffers.max_radar_scans", "must be >= 2");
  if (c.max_pose_samples < 2) reader.reject(p + "buffers.max_pose_samples", "must be >= 2");
  return c;
}

Status validate(const SyncConfig& c) {
  auto bad = [](const char* field, const char* why) {
    return error(StatusCode::kInvalidArgument, std::string("SyncConfig.") + field + " " + why);
  };
  if (c.radar_period_ns <= 0) return bad("radar_period_ns", "must be > 0");
  if (c.tolerance_ns <= 0) return bad("tolerance_ns", "must be > 0");
  if (c.live_max_wait_ns <= 0) return bad("live_max_wait_ns", "must be > 0");
  if (c.jump_threshold_ns <= 0) return bad("jump_threshold_ns", "must be > 0");
  if (c.max_extrapolation_ns < 0) return bad("max_extrapolation_ns", "must be >= 0");
  if (c.max_interpolation_gap_ns <= 0) return bad("max_interpolation_gap_ns", "must be > 0");
  if (c.gps_velocity_window_ns <= 0) return bad("gps_velocity_window_ns", "must be > 0");
  if (!std::isfinite(c.radar_yaw_in_body_deg)) return bad("radar_yaw_in_body_deg", "must be finite");
  if (c.max_pending_frames == 0) return bad("max_pending_frames", "must be > 0");
  if (c.max_radar_scans < 2) return bad("max_radar_scans", "must be >= 2");
  if (c.max_pose_samples < 2) return bad("max_pose_samples", "must be >= 2");
  return Status::ok();
}

}  // namespace usvt::sync
