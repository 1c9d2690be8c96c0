#pragma once
// Sensor samples as the stage libraries see them (no DDS types here).

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace usvt {

// Bits of RadarPoint::flags (same values as the IDL's POINT_* constants).
enum RadarPointFlag : std::uint16_t {
  kPointHasCompHeight = 1,
  kPointHasCompVelocity = 2,
  kPointHasUv = 4,
  kPointBehindCamera = 8,
  kPointOutsideImage = 16,
  kPointHasLabel = 32,
  kPointHasInstance = 64,
};

// One 4D radar detection: every column of the USVTrack radar CSV.
struct RadarPoint {
  float range_m = 0.0F;
  float doppler_mps = 0.0F;  // radial velocity, positive away from the radar
  float azimuth_deg = 0.0F;
  float elevation_deg = 0.0F;
  float power_db = 0.0F;
  float x_m = 0.0F;  // radar frame: x forward, y left, z up
  float y_m = 0.0F;
  float z_m = 0.0F;
  float comp_height_m = 0.0F;
  float comp_velocity_mps = 0.0F;  // ego-motion compensated radial velocity
  float u_px = 0.0F;
  float v_px = 0.0F;
  std::int16_t label = -1;     // 0-based class of the point, -1: none
  std::int32_t instance = -1;  // object instance, -1: none
  std::uint16_t flags = 0;     // RadarPointFlag bits
};

struct RadarScan {
  std::string sequence;
  std::uint32_t frame = 0;    // camera frame index the scan file belongs to (1-based), 0 if none
  std::int64_t stamp_ns = 0;  // sensor time [ns]
  std::vector<RadarPoint> points;
};

struct GpsFix {
  std::int64_t stamp_ns = 0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  int satellites = 0;
  double true_heading_deg = 0.0;
  double magnetic_heading_deg = 0.0;
  double ground_speed_mps = 0.0;
  bool valid = true;
};

struct ImuSample {
  std::int64_t stamp_ns = 0;
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
  double yaw_deg = 0.0;  // heading, clockwise from north
  double angular_velocity_radps[3] = {0.0, 0.0, 0.0};
  double linear_velocity_mps[3] = {0.0, 0.0, 0.0};
  double magnetic_field_ut[3] = {0.0, 0.0, 0.0};
};

enum class ImageEncoding { kJpeg, kBgr8 };

// A camera frame as bytes: JPEG exactly as on disk, or packed BGR8.
struct CameraFrame {
  std::string sequence;
  std::uint32_t frame = 0;  // 1-based frame index
  std::int64_t stamp_ns = 0;
  ImageEncoding encoding = ImageEncoding::kJpeg;
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  std::vector<std::uint8_t> data;
};

}  // namespace usvt
