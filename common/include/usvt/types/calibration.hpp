#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace usvt {

// Camera intrinsics, distortion and the radar-to-camera extrinsic.
struct Calibration {
  std::string source;  // file it came from
  std::uint32_t image_width_px = 0;
  std::uint32_t image_height_px = 0;
  std::array<double, 9> camera_matrix{};     // K, row-major [px]
  std::array<double, 5> distortion{};        // k1, k2, p1, p2, k3
  std::array<double, 16> radar_to_camera{};  // 4x4 row-major, radar frame -> camera optical frame [m]
  std::int64_t radar_time_offset_ns = 0;     // added to radar stamps to put them on the camera clock
};

}  // namespace usvt
