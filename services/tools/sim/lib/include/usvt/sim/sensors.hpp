#pragma once
// Radar, GPS and IMU models and the detection error model.
//
// Radar (Oculii EAGLE-like): scans at rate_hz; per target a detection probability falling with range, a point
// count ~ Poisson(mean_points * clamp((reference_range / range)^exponent, 0.3, 1.6) * size * (1 - 0.4
// occlusion)), points on the hull faces seen by the radar, range/angle/doppler noise and quantisation, power
// falling with range, water and bank clutter, bridge returns, water-multipath ghosts. Points carry label
// (class) and instance (target id); ghosts and clutter carry -1. comp_velocity = doppler + ego velocity along
// the line of sight.
//
// Detection error model (not a detector): from the ground truth of a frame, each annotated object is detected
// with a probability and a confidence that fall with low visibility, small size, distance, darkness (unlit
// targets), fog and lens droplets over the box; boxes get jitter that grows as the quality falls; false
// positives appear near the horizon and at lights.

#include <cstdint>
#include <utility>
#include <vector>

#include "usvt/dataset/mot.hpp"
#include "usvt/sim/scenario.hpp"
#include "usvt/sim/view.hpp"
#include "usvt/sim/world.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::sim {

struct RadarScanTime {
  double t_s = 0.0;         // true time from the sequence start
  std::uint32_t frame = 0;  // camera frame index the scan file belongs to (nearest frame)
};
// Scan times (phase 11 ms) and their frame indices; at most one scan per frame.
std::vector<RadarScanTime> radar_schedule(const Scenario& scenario);

class RadarModel {
 public:
  RadarModel(const Scenario& scenario, const World& world, const SensorRig& rig);

  // One scan at true time t. `occlusion` holds the camera occlusion fraction per target (World order) at the
  // nearest camera frame (the radar sits next to the camera). stamp_ns is on the radar clock.
  [[nodiscard]] RadarScan scan(const RadarScanTime& when, std::int64_t start_ns,
                               const std::vector<double>& occlusion, Rng& rng) const;

 private:
  void add_point(RadarScan& scan, const Eigen::Vector3d& point_w, const Eigen::Vector3d& point_velocity_w,
                 double power_db, int label, int instance, const EgoState& ego,
                 const Eigen::Isometry3d& w_to_r, Rng& rng) const;

  const Scenario& scenario_;
  const World& world_;
  const SensorRig& rig_;
};

// GPS fixes at gps_rate_hz: position with Gauss-Markov noise (sigma gps_noise_m, |error| < 2.4 m), course
// over ground, speed; stamps on the camera clock.
std::vector<GpsFix> simulate_gps(const Scenario& scenario, const World& world, std::int64_t start_ns,
                                 Rng& rng);
// IMU samples at imu_rate_hz: attitude (pitch bow-up, roll starboard-down, yaw = heading clockwise from
// north) with noise, body rates (x fwd, y left, z up) [rad/s], body velocity [m/s], earth field in the body
// frame [uT].
std::vector<ImuSample> simulate_imu(const Scenario& scenario, const World& world, std::int64_t start_ns,
                                    Rng& rng);

std::vector<dataset::DetRow> simulate_detections(const Scenario& scenario, const FrameView& view,
                                                 const std::vector<Droplet>& droplets, Rng& rng);

// True heading (clockwise from north) of a W-frame yaw, and W -> local east/north [m].
double heading_from_yaw_deg(const Scenario& scenario, double yaw_rad);
std::pair<double, double> world_to_east_north(const Scenario& scenario, double x_m, double y_m);
// (latitude, longitude) [deg] of an east/north offset [m] from the scenario's navigation origin, the way the
// simulated GPS encodes its fixes.
std::pair<double, double> east_north_to_geodetic(const Scenario& scenario, double east_m, double north_m);

}  // namespace usvt::sim
