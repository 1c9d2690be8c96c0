#pragma once
// The simulated world: a straight waterway (frame W: x along the waterway, y to the left, z up, origin on the
// water at the ego's start), its banks and bridges, the ego USV's motion with wave sway, and the targets'
// trajectories. Everything is a pure function of the scenario and the seed.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "usvt/sim/random.hpp"
#include "usvt/sim/scenario.hpp"
#include "usvt/types/geometry.hpp"

namespace usvt::sim {

// Attitude and position of a rigid body in W. yaw: counter-clockwise from +x; pitch: positive bow up; roll:
// positive starboard (right) side down [rad]. Rotation body -> W is Rz(yaw) * Ry(-pitch) * Rx(roll).
struct BodyPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
  [[nodiscard]] Eigen::Matrix3d rotation() const;
};

struct EgoState {
  BodyPose pose;
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  // of the body origin, in W
  Eigen::Vector3d angular_velocity_radps =
      Eigen::Vector3d::Zero();  // in the body frame (x fwd, y left, z up)
};

struct Waterway {
  WaterwayType type = WaterwayType::kWideRiver;
  double left_bank_y_m = 75.0;  // banks are the lines y = left / right (right < 0)
  double right_bank_y_m = -75.0;
  double bank_height_m = 2.0;   // top of the bank or wall above water
  bool vertical_walls = false;  // canal, moat, dock quay
};

// A bridge across the waterway at x = x_m: a deck and pillars between the openings.
struct Bridge {
  double x_m = 0.0;
  double deck_bottom_m = 6.0;
  double deck_thickness_m = 1.2;
  double deck_depth_m = 8.0;  // extent along x
  double pillar_width_m = 2.0;
  std::vector<double> pillar_y_m;
};

// Axis-aligned box part of a target's shape in its body frame (x fwd, y left, z up, origin at the water
// line).
struct ShapePart {
  std::vector<Eigen::Vector3d> vertices;  // a convex hull
  std::array<double, 3> color_bgr{};      // daylight albedo 0..255
};

struct TargetLight {
  Eigen::Vector3d position_m;  // body frame
  std::array<double, 3> color_bgr{};
};

struct TargetState {
  double x_m = 0.0, y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
};

struct Target {
  int id = 0;  // 1-based, unique in the sequence
  ObjectClass object_class = ObjectClass::kShip;
  double length_m = 0.0, width_m = 0.0, height_m = 0.0;
  bool lit = true;  // navigation and cabin lights on (only matters at night and nightfall)
  std::vector<ShapePart> parts;
  std::vector<TargetLight> lights;
  std::vector<TargetState> track;  // sampled every World::kStepS from t = 0

  // Corners of the bounding box of the hull in the body frame (8 points).
  [[nodiscard]] std::array<Eigen::Vector3d, 8> box_corners() const;
};

class World {
 public:
  static constexpr double kStepS = 1.0 / 150.0;  // common multiple of 30, 15, 10 and 50 Hz

  // Draws waterway, bridges and targets from `rng`.
  static World build(const Scenario& scenario, Rng& rng);

  [[nodiscard]] EgoState ego_at(double t_s) const;
  [[nodiscard]] TargetState target_at(const Target& target, double t_s) const;
  // Target body -> W pose at t (targets ride flat on the water).
  [[nodiscard]] BodyPose target_pose(const Target& target, double t_s) const;

  [[nodiscard]] const Waterway& waterway() const { return waterway_; }
  [[nodiscard]] const std::vector<Bridge>& bridges() const { return bridges_; }
  [[nodiscard]] const std::vector<Target>& targets() const { return targets_; }
  [[nodiscard]] double duration_s() const { return duration_s_; }

 private:
  // targets.encounters pairs of copies of `look` whose bearings meet at two ranges (scenario.hpp).
  void add_encounters(const Scenario& s, const Target& look, double y_lo, double y_hi, int& next_id,
                      Rng& rng);

  Waterway waterway_;
  std::vector<Bridge> bridges_;
  std::vector<Target> targets_;
  double duration_s_ = 0.0;
  // Ego motion parameters.
  EgoConfig ego_;
  double ego_start_y_m_ = 0.0;
  double phase_roll_ = 0.0, phase_pitch_ = 0.0, phase_heave_ = 0.0, phase_yaw_ = 0.0, phase_lateral_ = 0.0;
  // Wave slams (ego.jolts_per_minute), drawn from their own stream so other draws stay as they were.
  struct Jolt {
    double t_s = 0.0;
    double pitch_rad = 0.0, roll_rad = 0.0;
  };
  std::vector<Jolt> jolts_;
};

// Default width and bank height of a waterway type.
double default_width_m(WaterwayType type);
double default_bank_height_m(WaterwayType type);

}  // namespace usvt::sim
