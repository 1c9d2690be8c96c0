#pragma once
// Shared helpers of the sync tests: a known calibration and small sample builders.

#include <cstdint>
#include <string>

#include "usvt/sync/synchronizer.hpp"
#include "usvt/types/calibration.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::sync::test {

inline constexpr std::int64_t kMs = 1'000'000;

// 1000x800 image, fx = fy = 500, cx = 500, cy = 400, no distortion. Radar (x forward, y left, z up) -> camera
// optical (x right, y down, z forward), radar origin 0.5 m below and 1 m behind the camera.
inline Calibration test_calibration() {
  Calibration c;
  c.source = "test_calibration";
  c.image_width_px = 1000;
  c.image_height_px = 800;
  c.camera_matrix = {500.0, 0.0, 500.0, 0.0, 500.0, 400.0, 0.0, 0.0, 1.0};
  c.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  c.radar_to_camera = {0.0, -1.0, 0.0,  0.0,   //
                       0.0, 0.0,  -1.0, 0.5,   //
                       1.0, 0.0,  0.0,  -1.0,  //
                       0.0, 0.0,  0.0,  1.0};
  return c;
}

inline CameraFrameMeta camera_frame(std::uint32_t frame, std::int64_t stamp_ns,
                                    const std::string& seq = "s") {
  CameraFrameMeta m;
  m.sequence = seq;
  m.frame = frame;
  m.stamp_ns = stamp_ns;
  m.camera_seq = frame;
  return m;
}

inline RadarPoint radar_point(float x, float y, float z, float doppler = 0.0F) {
  RadarPoint p;
  p.x_m = x;
  p.y_m = y;
  p.z_m = z;
  p.doppler_mps = doppler;
  return p;
}

inline RadarScan radar_scan(std::uint32_t frame, std::int64_t stamp_ns, int points = 1) {
  RadarScan s;
  s.sequence = "s";
  s.frame = frame;
  s.stamp_ns = stamp_ns;
  for (int i = 0; i < points; ++i)
    s.points.push_back(radar_point(10.0F + static_cast<float>(i), 0.0F, 0.0F));
  return s;
}

inline GpsFix gps_fix(std::int64_t stamp_ns, double lat, double lon, double alt = 0.0) {
  GpsFix f;
  f.stamp_ns = stamp_ns;
  f.latitude_deg = lat;
  f.longitude_deg = lon;
  f.altitude_m = alt;
  f.satellites = 10;
  return f;
}

inline ImuSample imu_sample(std::int64_t stamp_ns, double yaw, double pitch = 0.0, double roll = 0.0) {
  ImuSample s;
  s.stamp_ns = stamp_ns;
  s.yaw_deg = yaw;
  s.pitch_deg = pitch;
  s.roll_deg = roll;
  return s;
}

}  // namespace usvt::sync::test
