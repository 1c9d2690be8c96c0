#pragma once
// RCM, the radar-camera matching cost of the USVTrack paper, and the radar evidence it needs (docs/rcm.md):
//   C = 1                                  if D̂_radar > θ_rcm or D_iou > θ_iou
//   C = α · D̂_radar + (1 − α) · D_iou      otherwise,      D̂_radar = 1 − exp(−λ · D_radar)
// D_radar is the Mahalanobis distance between the track's filtered radar velocity (vx, vy) and the velocity
// of the radar cluster associated with the detection, under the sum of both covariances; for a cluster whose
// 2-D velocity fit is ill-conditioned (a distant object seen over a narrow azimuth), between the track's
// velocity projected on the line of sight and the cluster's mean radial velocity (1 degree of freedom). It is
// scaled so that D̂_radar = θ_rcm at the chi quantile of `radar_gate_probability` (docs/rcm.md §2).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "usvt/track/config.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::track {

// Radar evidence of one detection: the cluster that supports its box.
struct RadarEvidence {
  bool valid = false;
  int cluster_index = -1;  // index into the frame's cluster vector
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // [m²/s²], floored at min_velocity_std²
  BoxTlwh image_box;
  // Radial-only evidence (2-D fit ill-conditioned): velocity_mps/covariance unused, the measurement is the
  // mean radial velocity along the unit line of sight.
  bool radial_only = false;
  Eigen::Vector2d line_of_sight = Eigen::Vector2d::UnitX();
  double radial_velocity_mps = 0.0;
  double radial_variance = 0.0;  // [m²/s²], floored at min_velocity_std²

  [[nodiscard]] int degrees_of_freedom() const { return radial_only ? 1 : 2; }
};

// The evidence one cluster gives (2-D velocity, or radial-only with rcm.radial_evidence); invalid when the
// cluster is not usable (no image box or velocity, fewer than min_point_count points).
RadarEvidence evidence_from_cluster(const RadarCluster& cluster, int index, const RcmConfig& config);

// For each box, the usable cluster (velocity and image box valid, enough points; with rcm.radial_evidence
// also clusters with only an ego-compensated radial velocity) whose image-box centre lies in the box;
// several: the largest IoU with the box wins, then the most points, then the lower index.
std::vector<RadarEvidence> associate_radar_evidence(const std::vector<BoxTlwh>& boxes,
                                                    const std::vector<RadarCluster>& clusters,
                                                    const RcmConfig& config);

// A track's radar velocity: a 2-D random-walk Kalman filter fed by the clusters of its matched detections.
struct RadarVelocityState {
  bool valid = false;
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  std::uint32_t last_update_frame = 0;
  std::uint32_t updates = 0;

  // Covariance grown by the random walk up to `frame`.
  [[nodiscard]] Eigen::Matrix2d covariance_at(std::uint32_t frame, const RcmConfig& config) const;
  // False when never updated or older than radar_state_max_age_frames.
  [[nodiscard]] bool usable_at(std::uint32_t frame, const RcmConfig& config) const;
  void update(const RadarEvidence& evidence, std::uint32_t frame, const RcmConfig& config);
};

// D_radar (not normalised); negative when either side has no evidence.
double radar_mahalanobis(const RadarVelocityState& track, const RadarEvidence& detection, std::uint32_t frame,
                         const RcmConfig& config);
// The scale applied to a raw Mahalanobis distance of `dof` degrees of freedom before λ: θ_rcm is reached at
// the chi quantile of config.radar_gate_probability (1 when that is 0: the paper-literal unscaled distance).
double radar_distance_scale(int dof, const RcmConfig& config);
// D̂_radar = 1 − exp(−λ D) for a raw Mahalanobis distance d of `dof` degrees of freedom, D = d / scale.
double normalize_radar_distance(double mahalanobis, int dof, const RcmConfig& config);
// D̂_radar of a track and a detection; config.missing_radar_distance when either side has no evidence.
double normalized_radar_distance(const RadarVelocityState& track, const RadarEvidence& detection,
                                 std::uint32_t frame, const RcmConfig& config);
// The RCM cost from the two distances.
double rcm_cost(double normalized_radar, double iou_distance, const RcmConfig& config);

}  // namespace usvt::track
