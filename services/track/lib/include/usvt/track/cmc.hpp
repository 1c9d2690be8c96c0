#pragma once
// Camera-motion compensation from the ego attitude, and the choice between it and the detector's image-based
// estimate (CmcConfig::mode).
//
// A pure rotation of the camera moves every distant point by the homography H = K R K^-1, where R turns
// directions of the previous camera frame into the current one. R comes from the IMU attitude of the two
// frames (EgoPose yaw/pitch/roll, the convention of usvt/sync/ego_pose.hpp: body x forward, y left, z up;
// body -> level = Rz(-yaw) Ry(-pitch) Rx(roll), yaw clockwise from north, pitch bow up, roll starboard down)
// and the body -> camera rotation of the calibration (radar -> camera rotation times body -> radar, the radar
// turned by radar_yaw_in_body_deg about z). Lens distortion and the camera's translation are ignored.
//
//   CameraMotionSelector cmc(config.cmc);
//   (void)cmc.set_camera(calibration);
//   input.motion = cmc.select(detections.motion, synced.ego);  // per frame, in frame order

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "usvt/common/status.hpp"
#include "usvt/track/config.hpp"
#include "usvt/types/calibration.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::track {

// Intrinsics and mounting of the camera, as the attitude homography needs them.
struct CameraRotationModel {
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();  // K [px]
  Eigen::Matrix3d body_to_camera =
      Eigen::Matrix3d::Identity();  // body (FLU) -> camera optical (x right, y down)
  int width_px = 0;
  int height_px = 0;
};

// kInvalidArgument when K is not a finite upper-triangular pinhole matrix with positive focal lengths, the
// radar -> camera block is not a rotation, the image size is zero, or the yaw is not finite.
[[nodiscard]] Expected<CameraRotationModel> camera_rotation_model(const Calibration& calibration,
                                                                  double radar_yaw_in_body_deg);

// Body -> level rotation of an attitude [deg] (convention above; the level frame's heading is fixed, so
// differences of two attitudes are those of the ENU attitude of usvt::sync).
Eigen::Matrix3d attitude_rotation(double yaw_deg, double pitch_deg, double roll_deg);

// Rotation taking directions in the previous camera frame to the current camera frame.
Eigen::Matrix3d camera_rotation_between(const Eigen::Matrix3d& body_to_camera, const EgoPose& previous,
                                        const EgoPose& current);

// The same rotation from the IMU body rates of the two frames (EgoPose::angular_velocity_radps, their mean
// over the interval between the poses' stamps): used instead of the attitude difference when rates_usable().
// Rates integrate the short-term turn without the attitude's absolute noise.
inline constexpr std::int64_t kMaxRateIntervalNs = 500'000'000;  // longer gaps: attitude difference
bool rates_usable(const EgoPose& previous, const EgoPose& current);
Eigen::Matrix3d camera_rotation_from_rates(const Eigen::Matrix3d& body_to_camera, const EgoPose& previous,
                                           const EgoPose& current);

// H = K R K^-1 of a camera rotation R, scaled so that H(2, 2) = 1.
Eigen::Matrix3d rotation_homography(const CameraRotationModel& camera, const Eigen::Matrix3d& rotation);
// The same for the attitude change (previous-frame pixels -> current-frame pixels).
Eigen::Matrix3d attitude_homography(const CameraRotationModel& camera, const EgoPose& previous,
                                    const EgoPose& current);

// Pixel mapped by a homography.
Eigen::Vector2d apply_homography(const Eigen::Matrix3d& h, const Eigen::Vector2d& pixel);

// Least-squares 2x3 affine (row-major, GlobalMotion::affine) of a homography over a grid_points x grid_points
// grid spanning the image (what BoT-SORT's Kalman compensation consumes).
std::array<double, 6> affine_from_homography(const Eigen::Matrix3d& h, int width_px, int height_px,
                                             int grid_points = 9);

struct CmcCounters {
  std::uint64_t frames = 0;
  std::uint64_t image_used = 0;       // frames compensated with the image estimate
  std::uint64_t imu_used = 0;         // frames compensated with the IMU estimate (fallbacks included)
  std::uint64_t imu_fallback = 0;     // image_then_imu: image estimate invalid, IMU estimate used instead
  std::uint64_t no_compensation = 0;  // frames left uncompensated (mode off, or no valid estimate)
  std::uint64_t imu_unavailable = 0;  // IMU estimate wanted but no attitude (this or the previous frame)
                                      // or no camera model
  std::uint64_t imu_rejected = 0;     // attitude change above max_rotation_deg (or not finite)
  std::uint64_t imu_from_rates = 0;   // IMU estimates made from body rates (the rest: attitude difference)
};

// Chooses the motion each frame's tracker update gets. Frames must be given in order, one select() per
// camera frame; the IMU estimate is the attitude change since the previous select().
class CameraMotionSelector {
 public:
  explicit CameraMotionSelector(const CmcConfig& config);

  // Camera for the IMU estimate (kInvalidArgument, model unchanged, on a bad calibration).
  [[nodiscard]] Status set_camera(const Calibration& calibration);
  [[nodiscard]] bool has_camera() const { return has_camera_; }
  // Whether select() looks at the attitude (imu, image_then_imu).
  [[nodiscard]] bool needs_attitude() const;

  // `image`: the detector's estimate for this frame; `ego`: this frame's pose (attitude_valid false or
  // nullptr: no attitude). Mode image returns `image` unchanged.
  GlobalMotion select(const GlobalMotion& image, const EgoPose* ego);
  GlobalMotion select(const GlobalMotion& image, const EgoPose& ego) { return select(image, &ego); }

  void reset();  // new sequence: forget the previous attitude
  [[nodiscard]] const CmcCounters& counters() const { return counters_; }
  [[nodiscard]] const CmcConfig& config() const { return config_; }

 private:
  enum class ImuResult { kValid, kUnavailable, kRejected };
  ImuResult imu_motion(const EgoPose* ego, GlobalMotion& out);

  CmcConfig config_;
  CameraRotationModel camera_;
  bool has_camera_ = false;
  bool has_previous_ = false;
  EgoPose previous_;
  CmcCounters counters_;
};

}  // namespace usvt::track
