#pragma once
// What the camera sees: the sensor rig (camera + radar on the ego, their calibration), the projection of
// target hulls and bridges clipped at a near plane, and per-frame ground truth: image boxes, out-of-frame
// fraction, occlusion by nearer targets and bridges, and visibility.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "usvt/common/status.hpp"
#include "usvt/geometry/camera_model.hpp"
#include "usvt/sim/scenario.hpp"
#include "usvt/sim/world.hpp"
#include "usvt/types/calibration.hpp"

namespace usvt::sim {

// Camera and radar rigidly mounted on the ego. Camera at body (0, 0, mount_height), looking along body x;
// radar at camera + mount_offset, axes x forward, y left, z up.
class SensorRig {
 public:
  [[nodiscard]] static Expected<SensorRig> make(const Scenario& scenario);

  [[nodiscard]] const Calibration& calibration() const { return calibration_; }
  [[nodiscard]] const geometry::CameraModel& camera() const { return camera_; }
  [[nodiscard]] int width_px() const { return static_cast<int>(calibration_.image_width_px); }
  [[nodiscard]] int height_px() const { return static_cast<int>(calibration_.image_height_px); }
  [[nodiscard]] double fx() const { return calibration_.camera_matrix[0]; }

  // Transforms between W and the camera optical frame (x right, y down, z forward) / radar frame at a pose.
  [[nodiscard]] Eigen::Isometry3d world_to_camera(const BodyPose& ego) const;
  [[nodiscard]] Eigen::Isometry3d world_to_radar(const BodyPose& ego) const;
  [[nodiscard]] Eigen::Vector3d radar_mount_body() const { return radar_mount_; }

  // Pixel of a camera-frame point (distorted); nullopt-like `ok = false` behind the near plane.
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& camera_point_m) const;

  static constexpr double kNearPlaneM = 0.5;

 private:
  SensorRig(Calibration calibration, geometry::CameraModel camera, Eigen::Vector3d camera_mount,
            Eigen::Vector3d radar_mount);
  Calibration calibration_;
  geometry::CameraModel camera_;
  Eigen::Vector3d camera_mount_;
  Eigen::Vector3d radar_mount_;
};

// Image polygon of a convex vertex set (camera frame) after clipping at the near plane: the convex hull of
// the projected clipped vertices. Empty if the set lies behind the near plane.
std::vector<Eigen::Vector2d> project_convex(const SensorRig& rig,
                                            const std::vector<Eigen::Vector3d>& camera_points);

struct PolygonPart {
  std::vector<Eigen::Vector2d> polygon;  // image pixels, may extend beyond the image
  std::array<double, 3> color_bgr{};
  double depth_m = 0.0;  // camera z of the part's centre
};

struct TargetView {
  std::size_t target_index = 0;
  int id = 0;
  ObjectClass object_class = ObjectClass::kShip;
  double distance_m = 0.0;  // camera to hull centre
  double depth_m = 0.0;     // camera z of the hull centre
  bool projected = false;   // some part in front of the camera
  std::vector<PolygonPart> parts;
  BoxTlwh full_box;  // bounding box of the projected hull, unclipped
  BoxTlwh box;       // clipped to the image
  double in_frame_fraction = 0.0;
  double occlusion = 0.0;   // fraction of the in-frame silhouette hidden by nearer targets and bridges
  double visibility = 0.0;  // in-frame * (1 - occlusion), reduced for unlit targets in the dark
  bool lit = true;
  bool annotated = false;  // written to gt.txt (in the image and at least 2 px each way)
};

struct BridgeView {
  std::vector<PolygonPart> parts;       // deck, pillars
  std::vector<Eigen::Vector2d> shadow;  // on the water, under the deck
  double depth_m = 0.0;
};

struct FrameView {
  std::uint32_t frame = 0;  // 1-based
  double t_s = 0.0;
  EgoState ego;
  std::vector<TargetView> targets;  // same order as World::targets()
  std::vector<BridgeView> bridges;
};

// Visibility factor of an unlit target: night 0.2, nightfall 0.6, day 1.
double unlit_visibility_factor(TimeOfDay time);

FrameView compute_frame_view(const World& world, const SensorRig& rig, const Scenario& scenario,
                             std::uint32_t frame, double t_s);

// Water droplets on the lens: a fixed set per sequence, each present for a span of frames.
struct Droplet {
  double u_px = 0.0, v_px = 0.0, radius_px = 0.0;
  std::uint32_t first_frame = 1, last_frame = 1;
};
std::vector<Droplet> draw_droplets(const Scenario& scenario, Rng& rng);

}  // namespace usvt::sim
