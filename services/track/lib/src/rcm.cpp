#include "usvt/track/rcm.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "usvt/geometry/iou.hpp"

namespace usvt::track {
namespace {

bool has_2d_velocity(const RadarCluster& cl) {
  return (cl.flags & kClusterVelocityValid) != 0 && std::isfinite(cl.velocity_x_mps) &&
         std::isfinite(cl.velocity_y_mps);
}

// Ill-conditioned fit over ego-compensated points: the cluster stage still measured the mean radial velocity.
bool has_radial_velocity(const RadarCluster& cl, const RcmConfig& config) {
  return config.radial_evidence && (cl.flags & kClusterVelocityIllConditioned) != 0 &&
         (cl.flags & kClusterDopplerOnly) == 0 && std::isfinite(cl.radial_velocity_mps) &&
         std::isfinite(cl.centroid_x_m) && std::isfinite(cl.centroid_y_m) &&
         (cl.centroid_x_m != 0.0 || cl.centroid_y_m != 0.0);
}

bool usable_cluster(const RadarCluster& cl, const RcmConfig& config) {
  if ((cl.flags & kClusterImageBoxValid) == 0 || cl.point_count < config.min_point_count) return false;
  return has_2d_velocity(cl) || has_radial_velocity(cl, config);
}

// Inverse of the chi distribution's CDF with 1 or 2 degrees of freedom.
double chi_quantile(int dof, double probability) {
  if (dof == 2) return std::sqrt(-2.0 * std::log(1.0 - probability));
  // dof 1: P(|z| <= q) = erf(q / sqrt 2), solved by bisection.
  double lo = 0.0;
  double hi = 40.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(mid / std::sqrt(2.0)) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

RadarEvidence evidence_from_cluster(const RadarCluster& cl, int index, const RcmConfig& config) {
  RadarEvidence ev;
  if (!usable_cluster(cl, config)) return ev;
  const double min_var = config.min_velocity_std_mps * config.min_velocity_std_mps;
  ev.valid = true;
  ev.cluster_index = index;
  ev.image_box = cl.image_box;
  if (!has_2d_velocity(cl)) {
    ev.radial_only = true;
    ev.line_of_sight = Eigen::Vector2d(cl.centroid_x_m, cl.centroid_y_m).normalized();
    ev.radial_velocity_mps = cl.radial_velocity_mps;
    ev.radial_variance = min_var;
    ev.velocity_mps = ev.radial_velocity_mps * ev.line_of_sight;
    ev.covariance = Eigen::Matrix2d::Identity() * min_var;
    return ev;
  }
  ev.velocity_mps << cl.velocity_x_mps, cl.velocity_y_mps;
  ev.covariance << cl.velocity_cov[0], cl.velocity_cov[1], cl.velocity_cov[1], cl.velocity_cov[2];
  if (!ev.covariance.allFinite()) ev.covariance.setZero();
  ev.covariance(0, 0) = std::max(ev.covariance(0, 0), min_var);
  ev.covariance(1, 1) = std::max(ev.covariance(1, 1), min_var);
  // Keep it positive definite: limit the correlation.
  const double limit = 0.99 * std::sqrt(ev.covariance(0, 0) * ev.covariance(1, 1));
  ev.covariance(0, 1) = ev.covariance(1, 0) = std::clamp(ev.covariance(0, 1), -limit, limit);
  return ev;
}

std::vector<RadarEvidence> associate_radar_evidence(const std::vector<BoxTlwh>& boxes,
                                                    const std::vector<RadarCluster>& clusters,
                                                    const RcmConfig& config) {
  std::vector<RadarEvidence> out(boxes.size());
  // Usable clusters sorted by image-box centre x, so each box scans only the clusters whose centre x is
  // inside it.
  std::vector<std::pair<double, std::size_t>> by_x;
  by_x.reserve(clusters.size());
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const RadarCluster& cl = clusters[c];
    if (!usable_cluster(cl, config)) continue;
    const double cx = cl.image_box.center_x();
    if (std::isfinite(cx)) by_x.emplace_back(cx, c);
  }
  std::sort(by_x.begin(), by_x.end());
  for (std::size_t d = 0; d < boxes.size(); ++d) {
    const BoxTlwh& box = boxes[d];
    const geometry::BoxTlbr det = geometry::to_tlbr(box);
    int best = -1;
    double best_iou = -1.0;
    auto first = std::lower_bound(by_x.begin(), by_x.end(), std::make_pair(det.x1, std::size_t{0}));
    for (auto it = first; it != by_x.end() && it->first <= det.x2; ++it) {
      const std::size_t c = it->second;
      const RadarCluster& cl = clusters[c];
      const double cx = cl.image_box.center_x();
      const double cy = cl.image_box.center_y();
      if (!(cx >= det.x1 && cx <= det.x2 && cy >= det.y1 && cy <= det.y2)) continue;
      const double overlap = geometry::iou_plain(det, geometry::to_tlbr(cl.image_box));
      const double score = std::isfinite(overlap) ? overlap : 0.0;
      const RadarCluster* current = best < 0 ? nullptr : &clusters[static_cast<std::size_t>(best)];
      if (current == nullptr || score > best_iou ||
          (score == best_iou && cl.point_count > current->point_count) ||
          (score == best_iou && cl.point_count == current->point_count && static_cast<int>(c) < best)) {
        best = static_cast<int>(c);
        best_iou = score;
      }
    }
    if (best < 0) continue;
    out[d] = evidence_from_cluster(clusters[static_cast<std::size_t>(best)], best, config);
  }
  return out;
}

Eigen::Matrix2d RadarVelocityState::covariance_at(std::uint32_t frame, const RcmConfig& config) const {
  const double frames = frame > last_update_frame ? static_cast<double>(frame - last_update_frame) : 0.0;
  const double q = config.velocity_process_noise_mps * config.velocity_process_noise_mps * frames;
  return covariance + q * Eigen::Matrix2d::Identity();
}

bool RadarVelocityState::usable_at(std::uint32_t frame, const RcmConfig& config) const {
  if (!valid) return false;
  return frame < last_update_frame || frame - last_update_frame <= static_cast<std::uint32_t>(std::max(
                                                                       0, config.radar_state_max_age_frames));
}

void RadarVelocityState::update(const RadarEvidence& evidence, std::uint32_t frame, const RcmConfig& config) {
  if (!evidence.valid) return;
  if (evidence.radial_only) {
    const Eigen::Vector2d& u = evidence.line_of_sight;
    if (!usable_at(frame, config)) {
      // Known along the line of sight only; the tangential component starts wide.
      const Eigen::Matrix2d along = u * u.transpose();
      const double tangential = config.radial_init_std_mps * config.radial_init_std_mps;
      velocity_mps = evidence.radial_velocity_mps * u;
      covariance = evidence.radial_variance * along + tangential * (Eigen::Matrix2d::Identity() - along);
    } else {
      const Eigen::Matrix2d prior = covariance_at(frame, config);
      const double innovation_var = u.dot(prior * u) + evidence.radial_variance;
      const Eigen::Vector2d gain = prior * u / innovation_var;
      velocity_mps += gain * (evidence.radial_velocity_mps - u.dot(velocity_mps));
      covariance = (Eigen::Matrix2d::Identity() - gain * u.transpose()) * prior;
      covariance = 0.5 * (covariance + covariance.transpose()).eval();
    }
  } else if (!usable_at(frame, config)) {
    velocity_mps = evidence.velocity_mps;
    covariance = evidence.covariance;
  } else {
    const Eigen::Matrix2d prior = covariance_at(frame, config);
    const Eigen::Matrix2d gain = prior * (prior + evidence.covariance).inverse();
    velocity_mps += gain * (evidence.velocity_mps - velocity_mps);
    covariance = (Eigen::Matrix2d::Identity() - gain) * prior;
    covariance = 0.5 * (covariance + covariance.transpose()).eval();
  }
  valid = true;
  last_update_frame = frame;
  ++updates;
}

double radar_mahalanobis(const RadarVelocityState& track, const RadarEvidence& detection, std::uint32_t frame,
                         const RcmConfig& config) {
  if (!detection.valid || !track.usable_at(frame, config)) return -1.0;
  if (detection.radial_only) {
    const Eigen::Vector2d& u = detection.line_of_sight;
    const double innovation_var = u.dot(track.covariance_at(frame, config) * u) + detection.radial_variance;
    return std::abs(detection.radial_velocity_mps - u.dot(track.velocity_mps)) / std::sqrt(innovation_var);
  }
  const Eigen::Matrix2d s = track.covariance_at(frame, config) + detection.covariance;
  const Eigen::Vector2d d = detection.velocity_mps - track.velocity_mps;
  const double squared = d.dot(s.inverse() * d);
  return std::sqrt(std::max(0.0, squared));
}

double normalized_radar_distance(const RadarVelocityState& track, const RadarEvidence& detection,
                                 std::uint32_t frame, const RcmConfig& config) {
  const double distance = radar_mahalanobis(track, detection, frame, config);
  if (distance < 0.0 || !std::isfinite(distance)) return config.missing_radar_distance;
  return normalize_radar_distance(distance, detection.degrees_of_freedom(), config);
}

double radar_distance_scale(int dof, const RcmConfig& config) {
  const double p = config.radar_gate_probability;
  if (!(p > 0.0 && p < 1.0) || !(config.theta_rcm > 0.0 && config.theta_rcm < 1.0)) return 1.0;
  // D̂ = theta_rcm  <=>  lambda * d / scale = -ln(1 - theta_rcm), at d = chi quantile.
  static thread_local double cached_p[3] = {-1.0, -1.0, -1.0};
  static thread_local double cached_q[3] = {0.0, 0.0, 0.0};
  const int k = dof == 1 ? 1 : 2;
  if (cached_p[k] != p) {
    cached_q[k] = chi_quantile(k, p);
    cached_p[k] = p;
  }
  return cached_q[k] * config.lambda / -std::log(1.0 - config.theta_rcm);
}

double normalize_radar_distance(double mahalanobis, int dof, const RcmConfig& config) {
  return 1.0 - std::exp(-config.lambda * mahalanobis / radar_distance_scale(dof, config));
}

double rcm_cost(double normalized_radar, double iou_distance, const RcmConfig& config) {
  if (normalized_radar > config.theta_rcm || iou_distance > config.theta_iou) return 1.0;
  return config.alpha * normalized_radar + (1.0 - config.alpha) * iou_distance;
}

}  // namespace usvt::track
