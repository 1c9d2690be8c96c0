#include "usvt/calib/target_jackknife.hpp"

#include <cmath>
#include <set>
#include <string>

#include <Eigen/Geometry>

#include "usvt/common/log.hpp"
#include "usvt/geometry/angles.hpp"

namespace usvt::calib {
namespace {

constexpr double kNsPerMs = 1e6;
using geometry::kRadToDeg;

Eigen::Matrix3d rotation_of(const std::array<double, 16>& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      r(i, j) = m[static_cast<std::size_t>(i * 4 + j)];
  }
  return r;
}

Eigen::Vector3d translation_of(const std::array<double, 16>& m) {
  return {m[3], m[7], m[11]};
}

std::set<int> targets_of(const std::vector<RadarFootprint>& footprints,
                         const std::vector<BoxObservation>& boxes) {
  std::set<int> with_radar;
  for (const auto& f : footprints) {
    if (f.instance >= 0) with_radar.insert(f.instance);
  }
  std::set<int> targets;
  for (const auto& b : boxes) {
    if (with_radar.count(b.instance) != 0) targets.insert(b.instance);
  }
  return targets;
}

}  // namespace

std::size_t count_targets(const std::vector<RadarFootprint>& footprints,
                          const std::vector<BoxObservation>& boxes) {
  return targets_of(footprints, boxes).size();
}

Expected<TargetJackknife> jackknife_by_target(const std::vector<RadarFootprint>& footprints,
                                              const std::vector<BoxObservation>& boxes,
                                              const Calibration& intrinsics, const Refinement& full,
                                              const RefinementConfig& config) {
  const std::set<int> targets = targets_of(footprints, boxes);
  TargetJackknife out;
  out.targets = targets.size();
  if (targets.size() < 3) {
    return error(StatusCode::kNotFound, "jackknife over targets: " + std::to_string(targets.size()) +
                                            " target(s) with radar and boxes (need 3)");
  }
  RefinementConfig leave_one_out = config;
  leave_one_out.offset_search_ns = 0;  // start at the full solve's offset, no profile search
  leave_one_out.log_result = false;
  const Eigen::Matrix3d full_rotation = rotation_of(full.radar_to_camera);
  const Eigen::Vector3d full_translation = translation_of(full.radar_to_camera);
  std::vector<TargetInfluence>& deltas = out.influence;
  std::vector<BoxObservation> kept;
  kept.reserve(boxes.size());
  for (int instance : targets) {
    kept.clear();
    for (const auto& b : boxes) {
      if (b.instance != instance) kept.push_back(b);
    }
    auto r = refine_waterline(footprints, kept, intrinsics, full.radar_to_camera, full.time_offset_ns,
                              leave_one_out);
    if (!r) {
      log::get().info("jackknife over targets: without instance {}: {}", instance, r.status().to_string());
      continue;
    }
    const Eigen::AngleAxisd turn(rotation_of(r->radar_to_camera) * full_rotation.transpose());
    TargetInfluence d;
    d.instance = instance;
    d.boxes = boxes.size() - kept.size();
    d.rotation_shift_deg = turn.axis() * turn.angle() * kRadToDeg;
    d.translation_shift_m = translation_of(r->radar_to_camera) - full_translation;
    d.offset_shift_ms = static_cast<double>(r->time_offset_ns - full.time_offset_ns) / kNsPerMs;
    deltas.push_back(d);
  }
  out.solved = deltas.size();
  if (deltas.size() < 3) {
    return error(StatusCode::kNotFound, "jackknife over targets: only " + std::to_string(deltas.size()) +
                                            " of " + std::to_string(targets.size()) +
                                            " leave-one-out solves succeeded (need 3)");
  }
  // Jackknife variance: (n - 1) / n x the sum of squared deviations from the leave-one-out mean.
  const double n = static_cast<double>(deltas.size());
  Eigen::Vector3d mean_r = Eigen::Vector3d::Zero(), mean_t = Eigen::Vector3d::Zero();
  double mean_o = 0.0;
  for (const auto& d : deltas) {
    mean_r += d.rotation_shift_deg / n;
    mean_t += d.translation_shift_m / n;
    mean_o += d.offset_shift_ms / n;
  }
  Eigen::Vector3d var_r = Eigen::Vector3d::Zero(), var_t = Eigen::Vector3d::Zero();
  double var_o = 0.0;
  for (const auto& d : deltas) {
    var_r += (d.rotation_shift_deg - mean_r).cwiseAbs2();
    var_t += (d.translation_shift_m - mean_t).cwiseAbs2();
    var_o += (d.offset_shift_ms - mean_o) * (d.offset_shift_ms - mean_o);
    const double shift = d.translation_shift_m.norm();
    if (shift > out.most_influential_shift_m) {
      out.most_influential_shift_m = shift;
      out.most_influential_instance = d.instance;
    }
  }
  const double factor = (n - 1.0) / n;
  out.rotation_sd_deg = (factor * var_r).cwiseSqrt();
  out.translation_sd_m = (factor * var_t).cwiseSqrt();
  out.offset_sd_ms = std::sqrt(factor * var_o);
  return out;
}

}  // namespace usvt::calib
