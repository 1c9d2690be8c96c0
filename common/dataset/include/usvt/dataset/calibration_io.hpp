#pragma once
// Calibration files, two forms.
//
// Text (calib/<seq>/NNNNNN.txt, one per frame): lines of a label token then numbers separated by spaces or
// commas, read in one of two ways (docs/dataset.md has the mapping):
// - by label, when a line carries a KITTI-style label (Tr_radar_to_cam, Tr_radar_to_camera, Tr_velo_to_cam,
//   P0..P3, R0_rect, Tr_imu_to_velo; case ignored, ':' optional): T from the first present of
//   Tr_radar_to_cam, Tr_radar_to_camera, Tr_velo_to_cam (12 numbers: 3x4 with 0 0 0 1 appended, or 16),
//   pre-multiplied by R0_rect (9 numbers) when present; P from P2, else P. Other labels are ignored; a line
//   without a label, a repeated used label or a missing T or P is a kParseError naming the file (and line).
// - by position otherwise (WaterScenes), the first two non-empty lines whatever their labels:
//   <label> 16 (or 12) floats   row-major 4x4 (3x4) radar -> camera optical frame transform T
//   <label> 12 floats           row-major 3x4 projection P;  (u, v) = (P T [x y z 1]^T)[0:2] / [2]
// The text form has no distortion and no image size (left 0; take them from seqinfo.ini). Assumption:
// WaterScenes writes P = K [I | 0] for points already in the camera frame, so K is P's left 3x3 (scaled so
// that P[2][2] = 1). If P's last column is not zero (P = K [I | t], as with a rectified stereo rig) the
// offset t = K^-1 p4 is folded into radar_to_camera so every projection is unchanged. A left 3x3 that is not
// upper triangular with positive fx, fy is rejected (kParseError).
//
// YAML (calib/<seq>.yaml, one per sequence):
//   image_width: 1920
//   image_height: 1080
//   camera_matrix: [fx, 0, cx, 0, fy, cy, 0, 0, 1]     # row-major K [px]
//   distortion: [k1, k2, p1, p2, k3]                   # OpenCV plumb-bob; optional, default zeros
//   radar_to_camera: [16 numbers]                      # row-major 4x4 [m]
//   radar_time_offset_ns: 0                            # optional
// Errors name the file, the line and the key. Unknown keys are rejected.

#include <array>
#include <string>
#include <string_view>

#include "usvt/common/status.hpp"
#include "usvt/types/calibration.hpp"

namespace usvt::dataset {

Expected<Calibration> parse_calibration_txt(std::string_view text, const std::string& source);
Expected<Calibration> read_calibration_txt(const std::string& path);
// Labels written: "Tr_radar_to_camera:" and "P:"; P = K [I | 0]. Distortion and image size are not
// representable.
std::string format_calibration_txt(const Calibration& calib);
Status write_calibration_txt(const std::string& path, const Calibration& calib);

Expected<Calibration> parse_calibration_yaml(std::string_view text, const std::string& source);
Expected<Calibration> read_calibration_yaml(const std::string& path);
std::string format_calibration_yaml(const Calibration& calib);
Status write_calibration_yaml(const std::string& path, const Calibration& calib);

// P = K [I | 0], row-major 3x4.
std::array<double, 12> projection_matrix(const Calibration& calib);
// Fills calib.camera_matrix from P (and folds a non-zero last column into radar_to_camera), rule above.
Status set_from_projection(const std::array<double, 12>& projection, Calibration& calib,
                           const std::string& source);

}  // namespace usvt::dataset
