#pragma once
// Per-frame perception results exchanged between stage libraries.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "usvt/types/geometry.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt {

struct Detection {
  BoxTlwh box;
  int class_id = 0;  // ObjectClass value
  double score = 0.0;
};

// Frame-to-frame global image motion, previous frame -> this frame.
struct GlobalMotion {
  bool valid = false;
  std::array<double, 6> affine{1.0, 0.0, 0.0, 0.0, 1.0, 0.0};  // row-major 2x3
};

struct FrameDetections {
  std::string sequence;
  std::uint32_t frame = 0;
  std::int64_t stamp_ns = 0;
  GlobalMotion motion;
  std::vector<Detection> detections;
};

// Ego pose in a local ENU frame anchored at the first GPS fix.
struct EgoPose {
  double east_m = 0.0, north_m = 0.0, up_m = 0.0;
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
  double velocity_east_mps = 0.0, velocity_north_mps = 0.0, velocity_up_mps = 0.0;
  bool position_valid = false;
  bool attitude_valid = false;
  double angular_velocity_radps[3] = {0.0, 0.0, 0.0};  // IMU body rates: x forward, y left, z up
  bool rates_valid = false;
  std::int64_t stamp_ns = 0;  // the time the pose is for (0: unknown)
  // The ENU frame's anchor (WGS-84), to turn ENU positions into latitude / longitude.
  bool origin_valid = false;
  double origin_latitude_deg = 0.0, origin_longitude_deg = 0.0, origin_altitude_m = 0.0;
};

enum SyncFlag : std::uint32_t {
  kSyncRadarLess = 1,
  kSyncPoseExtrapolated = 2,
  kSyncNoPose = 4,
  kSyncLateRadar = 8,
  kSyncNoCalibration = 16,  // no calibration yet: points not projected
  kSyncCompVelocityComputed =
      32,                   // some points' comp_velocity was computed by sync from doppler and ego motion
  kSyncForcedRelease = 64,  // released before its decision was final (buffer cap, clock jump, flush)
};

// One camera frame with its paired radar scan (points projected) and ego pose.
struct SyncedFrame {
  std::string sequence;
  std::uint32_t frame = 0;
  std::int64_t stamp_ns = 0;        // camera stamp
  std::int64_t radar_stamp_ns = 0;  // paired scan on the camera clock, 0 if radar-less
  std::uint32_t radar_frame = 0;
  std::int64_t time_offset_ns = 0;  // camera stamp - radar stamp
  std::uint32_t flags = 0;          // SyncFlag bits
  EgoPose ego;
  std::vector<RadarPoint> points;
  std::uint64_t camera_seq = 0;            // seq of the camera sample this frame refers to
  std::uint64_t calibration_revision = 0;  // revision of the calibration used for u/v (0: none)
};

enum ClusterFlag : std::uint32_t {
  kClusterVelocityValid = 1,           // 2D velocity fit well conditioned (velocity_x/y, cov, direction set)
  kClusterImageBoxValid = 2,           // at least one point projects into the image
  kClusterVelocityIllConditioned = 4,  // fit attempted but too few points / too little azimuth spread
  kClusterDopplerOnly = 8,             // no ego-compensated velocity: radial/2D velocity are relative to ego
};

struct RadarCluster {
  int id = 0;
  double centroid_x_m = 0.0, centroid_y_m = 0.0, centroid_z_m = 0.0;
  double range_m = 0.0;
  double azimuth_deg = 0.0;
  std::uint32_t point_count = 0;
  double mean_power_db = 0.0, max_power_db = 0.0;
  double radial_velocity_mps = 0.0;
  double velocity_x_mps = 0.0, velocity_y_mps = 0.0;
  std::array<double, 3> velocity_cov{};  // xx, xy, yy
  double direction_deg = 0.0;
  double extent_length_m = 0.0, extent_width_m = 0.0, extent_yaw_deg = 0.0;
  BoxTlwh image_box;
  int class_hint = -1;
  std::uint32_t flags = 0;  // ClusterFlag bits
  // Added by the cluster stage (not in the IDL message):
  double azimuth_spread_deg = 0.0;     // max - min point azimuth atan2(y, x)
  double velocity_residual_mps = 0.0;  // RMS residual of the 2D velocity fit
  double velocity_condition = 0.0;     // condition number of the fit's normal matrix
};

struct FrameClusters {
  std::string sequence;
  std::uint32_t frame = 0;
  std::int64_t stamp_ns = 0;
  bool radar_less = false;
  std::uint32_t input_points = 0;
  std::uint32_t filtered_points = 0;
  std::vector<RadarCluster> clusters;
};

enum class TrackState { kTentative, kTracked, kLost, kRemoved };

// Where a track is on the water (fusion mode with the ego pose, docs/fusion.md "World-frame state"): its
// radar clusters filtered in the local ENU frame of the ego pose. Uncertainties are 1-sigma.
struct TrackWorld {
  bool valid = false;
  double east_m = 0.0, north_m = 0.0;
  double velocity_east_mps = 0.0, velocity_north_mps = 0.0;
  double speed_mps = 0.0;       // over ground
  double course_deg = 0.0;      // over ground, clockwise from north [0, 360)
  double position_std_m = 0.0;  // along the larger axis of the position covariance
  double speed_std_mps = 0.0;
  double course_std_deg = 0.0;  // 180 when the speed is too small to tell a course
  bool geodetic_valid = false;  // the ENU anchor is known
  double latitude_deg = 0.0, longitude_deg = 0.0;
};

struct TrackOutput {
  std::uint64_t id = 0;
  int class_id = 0;
  BoxTlwh box;
  double score = 0.0;
  double velocity_u_pxps = 0.0, velocity_v_pxps = 0.0;
  double radar_velocity_x_mps = 0.0, radar_velocity_y_mps = 0.0;
  TrackState state = TrackState::kTracked;
  bool radar_supported = false;
  std::uint32_t age_frames = 0;
  std::uint32_t hits = 0;
  // Where the radar puts the object (fusion mode: the last cluster associated with the track, at most
  // fusion.coast_max_s old), radar frame: x forward, y left; bearing counter-clockwise from x.
  bool radar_position_valid = false;
  double range_m = 0.0;
  double bearing_deg = 0.0;
  double radar_x_m = 0.0, radar_y_m = 0.0;
  TrackWorld world;
};

}  // namespace usvt
