#include "usvt/track/rcm.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "usvt/geometry/iou.hpp"

namespace usvt::track {

std::vector<RadarEvidence> associate_radar_evidence(const std::vector<BoxTlwh>& boxes,
                                                    const std::vector<RadarCluster>& clusters,
                                                    const RcmConfig& config) {
  std::vector<RadarEvidence> out(boxes.size());
  const std::uint32_t needed = kClusterVelocityValid | kClusterImageBoxValid;
  const double min_var = config.min_velocity_std_mps * config.min_velocity_std_mps;
  // Usable clusters sorted by image-box centre x, so each box scans only the clusters whose centre x is
  // inside it.
  std::vector<std::pair<double, std::size_t>> by_x;
  by_x.reserve(clusters.size());
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const RadarCluster& cl = clusters[c];
    if ((cl.flags & needed) != needed || cl.point_count < config.min_point_count) continue;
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
      if (!std::isfinite(cl.velocity_x_mps) || !std::isfinite(cl.velocity_y_mps)) continue;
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
    const RadarCluster& cl = clusters[static_cast<std::size_t>(best)];
    RadarEvidence& ev = out[d];
    ev.valid = true;
    ev.cluster_index = best;
    ev.velocity_mps << cl.velocity_x_mps, cl.velocity_y_mps;
    ev.covariance << cl.velocity_cov[0], cl.velocity_cov[1], cl.velocity_cov[1], cl.velocity_cov[2];
    if (!ev.covariance.allFinite()) ev.covariance.setZero();
    ev.covariance(0, 0) = std::max(ev.covariance(0, 0), min_var);
    ev.covariance(1, 1) = std::max(ev.covariance(1, 1), min_var);
    // Keep it positive definite: limit the correlation.
    const double limit = 0.99 * std::sqrt(ev.covariance(0, 0) * ev.covariance(1, 1));
    ev.covariance(0, 1) = ev.covariance(1, 0) = std::clamp(ev.covariance(0, 1), -limit, limit);
    ev.image_box = cl.image_box;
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
  if (!usable_at(frame, config)) {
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
  const Eigen::Matrix2d s = track.covariance_at(frame, config) + detection.covariance;
  const Eigen::Vector2d d = detection.velocity_mps - track.velocity_mps;
  const double squared = d.dot(s.inverse() * d);
  return std::sqrt(std::max(0.0, squared));
}

double normalized_radar_distance(const RadarVelocityState& track, const RadarEvidence& detection,
                                 std::uint32_t frame, const RcmConfig& config) {
  const double distance = radar_mahalanobis(track, detection, frame, config);
  if (distance < 0.0 || !std::isfinite(distance)) return config.missing_radar_distance;
  return 1.0 - std::exp(-config.lambda * distance);
}

double rcm_cost(double normalized_radar, double iou_distance, const RcmConfig& config) {
  if (normalized_radar > config.theta_rcm || iou_distance > config.theta_iou) return 1.0;
  return config.alpha * normalized_radar + (1.0 - config.alpha) * iou_distance;
}

}  // namespace usvt::track
