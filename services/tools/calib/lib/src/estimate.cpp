#include "usvt/calib/estimate.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "median.hpp"
#include "usvt/common/log.hpp"
#include "usvt/geometry/angles.hpp"

namespace usvt::calib {

namespace {

using Tracks = std::map<int, std::vector<RadarObservation>>;

Tracks group_tracks(const std::vector<RadarObservation>& radar) {
  Tracks tracks;
  for (const auto& r : radar) {
    if (r.instance >= 0 && r.centroid_m.allFinite()) tracks[r.instance].push_back(r);
  }
  for (auto& [id, track] : tracks) {
    std::sort(track.begin(), track.end(),
              [](const RadarObservation& a, const RadarObservation& b) { return a.stamp_ns < b.stamp_ns; });
  }
  return tracks;
}

Correspondences pairs_at(const Tracks& tracks, const std::vector<ImageObservation>& image,
                         std::int64_t offset_ns, std::int64_t max_gap_ns) {
  Correspondences c;
  for (const auto& obs : image) {
    auto it = tracks.find(obs.instance);
    if (it == tracks.end() || !obs.center_px.allFinite()) continue;
    const auto& track = it->second;
    const std::int64_t t = obs.stamp_ns - offset_ns;  // on the radar clock
    auto after = std::lower_bound(track.begin(), track.end(), t,
                                  [](const RadarObservation& r, std::int64_t s) { return r.stamp_ns < s; });
    if (after == track.end()) continue;
    Eigen::Vector3d p;
    if (after->stamp_ns == t) {
      p = after->centroid_m;
    } else {
      if (after == track.begin()) continue;
      const auto before = after - 1;
      const std::int64_t gap = after->stamp_ns - before->stamp_ns;
      if (gap > max_gap_ns) continue;
      const double f = static_cast<double>(t - before->stamp_ns) / static_cast<double>(gap);
      p = before->centroid_m + f * (after->centroid_m - before->centroid_m);
    }
    c.radar_m.push_back(p);
    c.image_px.push_back(obs.center_px);
  }
  return c;
}

struct Camera {
  cv::Mat k;
  cv::Mat distortion;
};

struct Pose {
  cv::Mat rvec = cv::Mat::zeros(3, 1, CV_64F);
  cv::Mat tvec = cv::Mat::zeros(3, 1, CV_64F);
};

std::vector<double> squared_residuals(const Correspondences& c, const Camera& cam, const Pose& pose) {
  std::vector<cv::Point3d> object;
  object.reserve(c.radar_m.size());
  for (const auto& p : c.radar_m)
    object.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> projected;
  cv::projectPoints(object, pose.rvec, pose.tvec, cam.k, cam.distortion, projected);
  std::vector<double> r2(c.radar_m.size());
  cv::Mat rotation;
  cv::Rodrigues(pose.rvec, rotation);
  for (std::size_t i = 0; i < r2.size(); ++i) {
    const cv::Mat camera_point =
        rotation * cv::Mat(cv::Vec3d(object[i].x, object[i].y, object[i].z)) + pose.tvec;
    if (camera_point.at<double>(2) <= 0.0) {
      r2[i] = std::numeric_limits<double>::infinity();  // behind the camera: never an inlier
      continue;
    }
    const double du = projected[i].x - c.image_px[i].x();
    const double dv = projected[i].y - c.image_px[i].y();
    r2[i] = du * du + dv * dv;
  }
  return r2;
}

double truncated_cost(const std::vector<double>& r2, double threshold_px) {
  if (r2.empty()) return std::numeric_limits<double>::infinity();
  const double cap = threshold_px * threshold_px;
  double sum = 0.0;
  for (double v : r2)
    sum += std::min(v, cap);
  return sum / static_cast<double>(r2.size());
}

void to_cv(const Correspondences& c, const std::vector<std::size_t>* subset, std::vector<cv::Point3d>& object,
           std::vector<cv::Point2d>& image) {
  object.clear();
  image.clear();
  auto add = [&](std::size_t i) {
    object.emplace_back(c.radar_m[i].x(), c.radar_m[i].y(), c.radar_m[i].z());
    image.emplace_back(c.image_px[i].x(), c.image_px[i].y());
  };
  if (subset == nullptr) {
    for (std::size_t i = 0; i < c.radar_m.size(); ++i)
      add(i);
  } else {
    for (std::size_t i : *subset)
      add(i);
  }
}

// Inliers under `pose`, then LM on them; repeated so the inlier set settles. False if too few inliers.
bool refine(const Correspondences& c, const Camera& cam, const EstimationConfig& config, Pose& pose,
            std::vector<std::size_t>& inliers) {
  for (int round = 0; round < 3; ++round) {
    const auto r2 = squared_residuals(c, cam, pose);
    inliers.clear();
    for (std::size_t i = 0; i < r2.size(); ++i) {
      if (r2[i] < config.inlier_threshold_px * config.inlier_threshold_px) inliers.push_back(i);
    }
    if (inliers.size() < std::max<std::size_t>(6, config.min_correspondences / 2)) return false;
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    to_cv(c, &inliers, object, image);
    cv::solvePnPRefineLM(object, image, cam.k, cam.distortion, pose.rvec, pose.tvec,
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-10));
  }
  return true;
}

bool solve_ransac(const Correspondences& c, const Camera& cam, const EstimationConfig& config, Pose& pose,
                  std::vector<std::size_t>& inliers) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  to_cv(c, nullptr, object, image);
  std::vector<int> ransac_inliers;
  Pose p;
  const bool ok = cv::solvePnPRansac(object, image, cam.k, cam.distortion, p.rvec, p.tvec, false,
                                     config.ransac_iterations, static_cast<float>(config.inlier_threshold_px),
                                     0.999, ransac_inliers, cv::SOLVEPNP_EPNP);
  if (!ok) return false;
  if (!refine(c, cam, config, p, inliers)) return false;
  pose = p;
  return true;
}

std::array<double, 16> to_matrix(const Pose& pose) {
  cv::Mat r;
  cv::Rodrigues(pose.rvec, r);
  std::array<double, 16> m{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      m[static_cast<std::size_t>(i * 4 + j)] = r.at<double>(i, j);
    m[static_cast<std::size_t>(i * 4 + 3)] = pose.tvec.at<double>(i);
  }
  m[15] = 1.0;
  return m;
}

}  // namespace

Correspondences correspondences_at(const std::vector<RadarObservation>& radar,
                                   const std::vector<ImageObservation>& image, std::int64_t offset_ns,
                                   std::int64_t max_interpolation_gap_ns) {
  return pairs_at(group_tracks(radar), image, offset_ns, max_interpolation_gap_ns);
}

std::pair<double, double> extrinsic_difference(const std::array<double, 16>& a,
                                               const std::array<double, 16>& b) {
  Eigen::Matrix3d ra, rb;
  Eigen::Vector3d ta, tb;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      ra(i, j) = a[static_cast<std::size_t>(i * 4 + j)];
      rb(i, j) = b[static_cast<std::size_t>(i * 4 + j)];
    }
    ta(i) = a[static_cast<std::size_t>(i * 4 + 3)];
    tb(i) = b[static_cast<std::size_t>(i * 4 + 3)];
  }
  const double angle = Eigen::AngleAxisd(ra.transpose() * rb).angle() * 180.0 / geometry::kPi;
  return {angle, (ta - tb).norm()};
}

Expected<Estimate> estimate(const std::vector<RadarObservation>& radar,
                            const std::vector<ImageObservation>& image, const Calibration& intrinsics,
                            const EstimationConfig& config) {
  if (config.offset_max_ns < config.offset_min_ns || config.coarse_step_ns <= 0 ||
      config.fine_resolution_ns <= 0 || config.inlier_threshold_px <= 0.0 || config.ransac_iterations <= 0 ||
      config.min_correspondences < 6) {
    return error(StatusCode::kInvalidArgument,
                 "calibration estimation config: need offset_max >= offset_min, steps > 0, threshold > 0, "
                 "iterations > 0, min_correspondences >= 6");
  }
  if (!(intrinsics.camera_matrix[0] > 0.0) || !(intrinsics.camera_matrix[4] > 0.0)) {
    return error(StatusCode::kInvalidArgument, intrinsics.source + ": camera_matrix: fx and fy must be > 0");
  }
  Camera cam;
  cam.k = cv::Mat(3, 3, CV_64F);
  for (int i = 0; i < 9; ++i)
    cam.k.at<double>(i / 3, i % 3) = intrinsics.camera_matrix[static_cast<std::size_t>(i)];
  cam.distortion = cv::Mat(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i)
    cam.distortion.at<double>(0, i) = intrinsics.distortion[static_cast<std::size_t>(i)];

  const Tracks tracks = group_tracks(radar);
  Estimate result;
  Pose best_pose;
  double best_cost = std::numeric_limits<double>::infinity();
  std::int64_t best_offset = 0;
  bool found = false;

  // Coarse grid: an independent RANSAC solution at each offset.
  for (std::int64_t d = config.offset_min_ns; d <= config.offset_max_ns; d += config.coarse_step_ns) {
    const Correspondences c = pairs_at(tracks, image, d, config.max_interpolation_gap_ns);
    OffsetCost entry{d, std::numeric_limits<double>::infinity(), c.radar_m.size()};
    if (c.radar_m.size() >= config.min_correspondences) {
      Pose pose;
      std::vector<std::size_t> inliers;
      if (solve_ransac(c, cam, config, pose, inliers)) {
        entry.cost_px2 = truncated_cost(squared_residuals(c, cam, pose), config.inlier_threshold_px);
        if (entry.cost_px2 < best_cost) {
          best_cost = entry.cost_px2;
          best_offset = d;
          best_pose = pose;
          found = true;
        }
      }
    }
    result.offset_curve.push_back(entry);
  }
  if (!found) {
    return error(StatusCode::kNotFound, "calibration estimation: fewer than " +
                                            std::to_string(config.min_correspondences) +
                                            " usable radar-image pairs (or no PnP solution) at every offset");
  }

  // Golden section around the best grid point, warm-started from its pose.
  auto cost_at = [&](std::int64_t d, Pose* out) {
    const Correspondences c = pairs_at(tracks, image, d, config.max_interpolation_gap_ns);
    if (c.radar_m.size() < config.min_correspondences) return std::numeric_limits<double>::infinity();
    Pose pose = best_pose;
    std::vector<std::size_t> inliers;
    if (!refine(c, cam, config, pose, inliers)) return std::numeric_limits<double>::infinity();
    if (out != nullptr) *out = pose;
    return truncated_cost(squared_residuals(c, cam, pose), config.inlier_threshold_px);
  };
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = static_cast<double>(std::max(config.offset_min_ns, best_offset - config.coarse_step_ns));
  double hi = static_cast<double>(std::min(config.offset_max_ns, best_offset + config.coarse_step_ns));
  double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
  double f1 = cost_at(std::llround(x1), nullptr), f2 = cost_at(std::llround(x2), nullptr);
  while (hi - lo > static_cast<double>(config.fine_resolution_ns)) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - golden * (hi - lo);
      f1 = cost_at(std::llround(x1), nullptr);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + golden * (hi - lo);
      f2 = cost_at(std::llround(x2), nullptr);
    }
  }
  std::int64_t fine_offset = std::llround(0.5 * (lo + hi));
  Pose fine_pose = best_pose;
  const double fine_cost = cost_at(fine_offset, &fine_pose);
  if (!(fine_cost <= best_cost)) {
    fine_offset = best_offset;
    fine_pose = best_pose;
  }

  const Correspondences c = pairs_at(tracks, image, fine_offset, config.max_interpolation_gap_ns);
  std::vector<std::size_t> inliers;
  Pose final_pose = fine_pose;
  if (!refine(c, cam, config, final_pose, inliers)) {
    return error(StatusCode::kInternal, "calibration estimation: refinement lost its inliers");
  }
  const auto r2 = squared_residuals(c, cam, final_pose);
  double sum = 0.0;
  for (std::size_t i : inliers)
    sum += r2[i];

  result.radar_to_camera = to_matrix(final_pose);
  result.time_offset_ns = fine_offset;
  result.correspondences = c.radar_m.size();
  result.inliers = inliers.size();
  result.rms_reprojection_px = std::sqrt(sum / static_cast<double>(inliers.size()));
  result.median_reprojection_px = std::sqrt(upper_median(r2));
  log::get().info("calibration estimate: offset {} ns, {} of {} pairs inliers, rms {:.3f} px", fine_offset,
                  inliers.size(), c.radar_m.size(), result.rms_reprojection_px);
  return result;
}

}  // namespace usvt::calib
