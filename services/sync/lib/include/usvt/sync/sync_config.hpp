#pragma once
// Configuration of the synchronizer (deploy/config/sync.yaml, section "sync"). Durations are given in ms in
// the file and held in ns here.

#include <cstdint>
#include <string>

#include "usvt/common/config.hpp"
#include "usvt/common/status.hpp"

namespace usvt::sync {

enum class VelocitySource {
  kGpsSpeed,     // GPS ground speed along the GPS true-north course
  kGpsPosition,  // least-squares slope of the ENU positions within a window around the frame time
  kImu,          // IMU body-frame linear velocity rotated into ENU by the attitude
};
const char* to_string(VelocitySource source);

struct SyncConfig {
  // Pairing
  std::int64_t radar_period_ns = 66'666'667;    // nominal radar period (15 Hz)
  std::int64_t tolerance_ns = 33'333'333;       // |camera - radar| allowed, default half a radar period
  bool use_calibration_time_offset = true;      // offset from Calibration::radar_time_offset_ns ...
  std::int64_t radar_time_offset_ns = 0;        // ... or this one; added to radar stamps
  std::int64_t live_max_wait_ns = 500'000'000;  // live mode: longest hold of a frame for late inputs
  bool live_wait_for_pose = false;              // live mode: also hold frames until GPS/IMU bracket them
  // Live mode: pair with the best scan already received within tolerance instead of waiting to see whether a
  // later one is nearer (that wait is up to a radar period plus the tolerance).
  bool live_causal_radar = false;
  std::int64_t jump_threshold_ns = 1'000'000'000;  // a stamp step beyond this (either way) is a jump

  // Ego pose
  std::int64_t max_extrapolation_ns = 500'000'000;        // beyond: the pose part is invalid
  std::int64_t max_interpolation_gap_ns = 1'000'000'000;  // bracketing samples further apart: extrapolate
  VelocitySource velocity_source = VelocitySource::kGpsSpeed;
  std::int64_t gps_velocity_window_ns = 1'000'000'000;  // kGpsPosition: window width

  // Radar points
  bool compensate_doppler = true;  // fill comp_velocity from doppler and ego velocity when a point lacks it
  double radar_yaw_in_body_deg = 0.0;  // radar x axis relative to the body's forward axis, counter-clockwise
  bool project_points = true;

  // Buffers (bound the memory when a stream stalls)
  std::uint32_t max_pending_frames = 300;
  std::uint32_t max_radar_scans = 64;
  std::uint32_t max_pose_samples = 4000;
};

// Reads the keys under `prefix` ("sync" in deploy/config/sync.yaml); every problem is recorded in the reader
// (call reader.finish() afterwards). Domain errors (tolerance <= 0, ...) are rejected naming the key.
SyncConfig read_sync_config(config::ConfigReader& reader, const std::string& prefix = "sync");

// Checks the values of a config built in code. kInvalidArgument naming the field.
[[nodiscard]] Status validate(const SyncConfig& config);

}  // namespace usvt::sync
