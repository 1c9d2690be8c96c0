#include "usvt/calib/waterline_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "median.hpp"
#include "usvt/common/log.hpp"
#include "usvt/geometry/angles.hpp"

namespace usvt::calib {

namespace {

constexpr double kNsPerMs = 1e6;
constexpr int kExtrinsicParams = 6;  // rotation increment (3), translation (3)
constexpr int kParams = 7;           // + offset [ms]
constexpr double kFoldMargin = 1.5;  // undistorted radius beyond the image corners' x this: not projected
constexpr double kMinSigmaPx = 0.05;

using Vector7d = Eigen::Matrix<double, kParams, 1>;
using Matrix7d = Eigen::Matrix<double, kParams, kParams>;

struct Intrinsics {
  double fx = 0, fy = 0, skew = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  double max_radius2 = std::numeric_limits<double>::infinity();

  // False when the point is too near, behind, or so far off-axis that the polynomial folds back.
  bool project(const Eigen::Vector3d& c, double min_depth_m, Eigen::Vector2d& uv) const {
    if (!(c.z() > min_depth_m)) return false;
    const double x = c.x() / c.z(), y = c.y() / c.z();
    const double r2 = x * x + y * y;
    if (r2 > max_radius2) return false;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    uv = {fx * xd + skew * yd + cx, fy * yd + cy};
    return true;
  }
};

struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// Parameters: x(0..2) rotation increment on the left of the base rotation, x(3..5) translation, x(6) offset
// relative to the base offset [ms].
Pose pose_of(const Pose& base, const Vector7d& x) {
  Pose p;
  p.rotation = exp_so3(x.head<3>()) * base.rotation;
  p.translation = x.segment<3>(3);
  return p;
}

// Image anchor of a footprint: (midpoint of min and max column, max row), and the points that give it.
struct Prediction {
  bool valid = false;
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero();
  std::size_t left = 0, right = 0, bottom = 0;  // indices into the footprint's points
};

const std::vector<Eigen::Vector3d>& waterline_of(const RadarFootprint& fp) {
  return fp.waterline_m.empty() ? fp.points_m : fp.waterline_m;
}

Prediction predict(const RadarFootprint& fp, const Pose& pose, const Intrinsics& cam, double min_depth_m) {
  Prediction p;
  double min_u = std::numeric_limits<double>::infinity(), max_u = -min_u, max_v = -min_u;
  for (std::size_t i = 0; i < fp.points_m.size(); ++i) {
    Eigen::Vector2d uv;
    if (!cam.project(pose.rotation * fp.points_m[i] + pose.translation, min_depth_m, uv)) return p;
    if (uv.x() < min_u) {
      min_u = uv.x();
      p.left = i;
    }
    if (uv.x() > max_u) {
      max_u = uv.x();
      p.right = i;
    }
  }
  const auto& waterline = waterline_of(fp);
  for (std::size_t i = 0; i < waterline.size(); ++i) {
    Eigen::Vector2d uv;
    if (!cam.project(pose.rotation * waterline[i] + pose.translation, min_depth_m, uv)) return p;
    if (uv.y() > max_v) {
      max_v = uv.y();
      p.bottom = i;
    }
  }
  p.valid = !fp.points_m.empty() && !waterline.empty();
  p.anchor = {0.5 * (min_u + max_u), max_v};
  return p;
}

// The anchor with the extreme points held fixed (its derivative is that of the piecewise-smooth anchor).
bool anchor_at(const RadarFootprint& fp, const Prediction& which, const Pose& pose, const Intrinsics& cam,
               Eigen::Vector2d& anchor) {
  Eigen::Vector2d l, r, b;
  auto to_cam = [&](const Eigen::Vector3d& q) {
    return Eigen::Vector3d(pose.rotation * q + pose.translation);
  };
  if (!cam.project(to_cam(fp.points_m[which.left]), 0.0, l) ||
      !cam.project(to_cam(fp.points_m[which.right]), 0.0, r) ||
      !cam.project(to_cam(waterline_of(fp)[which.bottom]), 0.0, b)) {
    return false;
  }
  anchor = {0.5 * (l.x() + r.x()), b.y()};
  return true;
}

struct Track {
  std::vector<const RadarFootprint*> scans;  // by stamp
  std::vector<std::size_t> index;            // into the flat prediction array
};

struct Bracket {
  bool valid = false;
  std::size_t before = 0, after = 0;  // flat prediction indices
  double fraction = 0.0;              // weight of `after`
  double gap_ns = 0.0;
};

Bracket bracket(const Track& track, std::int64_t radar_ns, std::int64_t max_gap_ns) {
  Bracket b;
  const auto& s = track.scans;
  auto it = std::lower_bound(s.begin(), s.end(), radar_ns,
                             [](const RadarFootprint* f, std::int64_t t) { return f->stamp_ns < t; });
  if (it == s.end()) return b;
  const auto k = static_cast<std::size_t>(it - s.begin());
  if ((*it)->stamp_ns == radar_ns) {
    // On a scan: interpolate towards the next one so the offset derivative exists.
    if (k + 1 < s.size() && s[k + 1]->stamp_ns - radar_ns <= max_gap_ns) {
      b = {true, track.index[k], track.index[k + 1], 0.0,
           static_cast<double>(s[k + 1]->stamp_ns - (*it)->stamp_ns)};
    } else if (k > 0 && radar_ns - s[k - 1]->stamp_ns <= max_gap_ns) {
      b = {true, track.index[k - 1], track.index[k], 1.0, static_cast<double>(radar_ns - s[k - 1]->stamp_ns)};
    }
    return b;
  }
  if (k == 0) return b;
  const std::int64_t gap = s[k]->stamp_ns - s[k - 1]->stamp_ns;
  if (gap > max_gap_ns) return b;
  b = {true, track.index[k - 1], track.index[k],
       static_cast<double>(radar_ns - s[k - 1]->stamp_ns) / static_cast<double>(gap),
       static_cast<double>(gap)};
  return b;
}

double huber(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? 0.5 * r * r : delta * (a - 0.5 * delta);
}
double huber_weight(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? 1.0 : delta / a;
}

class Problem {
 public:
  Problem(const std::vector<RadarFootprint>& footprints, const std::vector<BoxObservation>& boxes,
          const Intrinsics& cam, const Pose& base, std::int64_t base_offset_ns,
          const RefinementConfig& config)
      : boxes_(boxes), cam_(cam), base_(base), base_offset_ns_(base_offset_ns), config_(config) {
    std::map<int, std::vector<const RadarFootprint*>> by_instance;
    for (const auto& f : footprints) {
      const std::size_t returns = f.returns > 0 ? f.returns : f.points_m.size();
      if (f.instance >= 0 && returns >= config.min_points) by_instance[f.instance].push_back(&f);
    }
    for (auto& [id, list] : by_instance) {
      std::sort(list.begin(), list.end(),
                [](const RadarFootprint* a, const RadarFootprint* b) { return a->stamp_ns < b->stamp_ns; });
      Track t;
      for (const RadarFootprint* f : list) {
        if (!t.scans.empty() && t.scans.back()->stamp_ns == f->stamp_ns) continue;  // duplicate stamp
        t.scans.push_back(f);
        t.index.push_back(flat_.size());
        flat_.push_back(f);
      }
      tracks_.emplace(id, std::move(t));
    }
    inlier_.assign(boxes_.size(), true);
    support_.assign(boxes_.size(), true);
  }

  // Restricts the cost to the boxes that have a prediction at every offset of `offsets_ms` (x's extrinsic),
  // so that costs along an offset profile compare the same boxes: a box that gains or loses its bracketing
  // scans would otherwise step the cost by the missing-box penalty. Empty: all boxes again.
  void restrict_support(const Vector7d& x, const std::vector<double>& offsets_ms) {
    support_.assign(boxes_.size(), true);
    std::vector<Eigen::Vector2d> r;
    std::vector<bool> valid;
    for (const double d : offsets_ms) {
      Vector7d at = x;
      at(6) = d;
      residuals(at, r, valid);
      for (std::size_t i = 0; i < valid.size(); ++i)
        support_[i] = support_[i] && valid[i];
    }
  }

  std::int64_t offset_ns(const Vector7d& x) const {
    return base_offset_ns_ + static_cast<std::int64_t>(std::llround(x(6) * kNsPerMs));
  }

  // Residuals (box - prediction) of every box; valid[i] false where there is no prediction.
  void residuals(const Vector7d& x, std::vector<Eigen::Vector2d>& r, std::vector<bool>& valid,
                 std::vector<Prediction>* predictions_out = nullptr,
                 std::vector<Bracket>* brackets_out = nullptr) const {
    const Pose pose = pose_of(base_, x);
    std::vector<Prediction> predictions(flat_.size());
    for (std::size_t i = 0; i < flat_.size(); ++i)
      predictions[i] = predict(*flat_[i], pose, cam_, config_.min_depth_m);
    r.assign(boxes_.size(), Eigen::Vector2d::Zero());
    valid.assign(boxes_.size(), false);
    std::vector<Bracket> brackets(boxes_.size());
    const std::int64_t d = offset_ns(x);
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
      const auto it = tracks_.find(boxes_[i].instance);
      if (it == tracks_.end()) continue;
      const Bracket b = bracket(it->second, boxes_[i].stamp_ns - d, config_.max_interpolation_gap_ns);
      if (!b.valid || !predictions[b.before].valid || !predictions[b.after].valid) continue;
      const Eigen::Vector2d pred =
          (1.0 - b.fraction) * predictions[b.before].anchor + b.fraction * predictions[b.after].anchor;
      const BoxTlwh& box = boxes_[i].box;
      r[i] = Eigen::Vector2d(box.center_x(), box.bottom()) - pred;
      valid[i] = true;
      brackets[i] = b;
    }
    if (predictions_out != nullptr) *predictions_out = std::move(predictions);
    if (brackets_out != nullptr) *brackets_out = std::move(brackets);
  }

  double cost(const std::vector<Eigen::Vector2d>& r, const std::vector<bool>& valid) const {
    // A box without a prediction costs as much as a rejected one, so losing coverage never pays.
    const double delta = config_.huber_sigmas;
    const double missing = 2.0 * huber(config_.outlier_sigmas, delta);
    double c = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!inlier_[i] || !support_[i]) continue;
      c += valid[i] ? huber(r[i].x() / sigma_.x(), delta) + huber(r[i].y() / sigma_.y(), delta) : missing;
    }
    return c;
  }

  // One LM solve from x (the offset held when fix_offset); returns the iterations used.
  int solve(Vector7d& x, bool fix_offset) const {
    std::vector<Eigen::Vector2d> r;
    std::vector<bool> valid;
    std::vector<Prediction> predictions;
    std::vector<Bracket> brackets;
    residuals(x, r, valid, &predictions, &brackets);
    double current = cost(r, valid);
    double lambda = 1e-3;
    const double max_offset_ms = static_cast<double>(config_.max_offset_step_ns) / kNsPerMs;
    int it = 0;
    for (; it < config_.max_iterations; ++it) {
      // Jacobian of each valid prediction w.r.t. the extrinsic, extreme points held fixed (central
      // differences).
      std::vector<Eigen::Matrix<double, 2, kExtrinsicParams>> jacobians(flat_.size());
      std::vector<bool> has_jacobian(flat_.size(), false);
      for (std::size_t i = 0; i < boxes_.size(); ++i) {
        if (!valid[i] || !inlier_[i]) continue;
        for (std::size_t k : {brackets[i].before, brackets[i].after}) {
          if (has_jacobian[k]) continue;
          has_jacobian[k] = jacobian(*flat_[k], predictions[k], x, jacobians[k]);
        }
      }
      Matrix7d h = Matrix7d::Zero();
      Vector7d g = Vector7d::Zero();
      for (std::size_t i = 0; i < boxes_.size(); ++i) {
        if (!valid[i] || !inlier_[i]) continue;
        const Bracket& b = brackets[i];
        if (!has_jacobian[b.before] || !has_jacobian[b.after]) continue;
        Eigen::Matrix<double, 2, kParams> j;
        j.leftCols<kExtrinsicParams>() =
            -((1.0 - b.fraction) * jacobians[b.before] + b.fraction * jacobians[b.after]);
        // r = box - pred(stamp - d): dr/dd = slope of the prediction in time.
        j.col(6) = (predictions[b.after].anchor - predictions[b.before].anchor) / b.gap_ns * kNsPerMs;
        for (int row = 0; row < 2; ++row) {
          const double sigma = sigma_(row);
          const double w = huber_weight(r[i](row) / sigma, config_.huber_sigmas) / (sigma * sigma);
          h += w * j.row(row).transpose() * j.row(row);
          g += w * j.row(row).transpose() * r[i](row);
        }
      }
      if (fix_offset) {
        h.row(6).setZero();
        h.col(6).setZero();
        h(6, 6) = 1.0;
        g(6) = 0.0;
      }
      bool improved = false;
      for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
        Matrix7d damped = h;
        for (int k = 0; k < kParams; ++k)
          damped(k, k) += lambda * std::max(h(k, k), 1e-9);
        const Vector7d step = damped.ldlt().solve(-g);
        if (!step.allFinite()) break;
        Vector7d candidate = x + step;
        candidate(6) = std::clamp(candidate(6), -max_offset_ms, max_offset_ms);
        std::vector<Eigen::Vector2d> r2;
        std::vector<bool> valid2;
        std::vector<Prediction> predictions2;
        std::vector<Bracket> brackets2;
        residuals(candidate, r2, valid2, &predictions2, &brackets2);
        const double c2 = cost(r2, valid2);
        if (c2 < current) {
          const double decrease = current - c2;
          x = candidate;
          r = std::move(r2);
          valid = std::move(valid2);
          predictions = std::move(predictions2);
          brackets = std::move(brackets2);
          lambda = std::max(lambda / 3.0, 1e-9);
          improved = true;
          if (decrease < 1e-10 * current || step.norm() < 1e-10) return it + 1;
          current = c2;
        } else {
          lambda *= 4.0;
        }
      }
      if (!improved) break;
    }
    return it;
  }

  // Sets each axis' residual scale from its spread at x (1.4826 MAD) and, with reject_boxes, drops the boxes
  // beyond outlier_sigmas of it (all boxes are judged again: an earlier rejection may have been the start's).
  void rescale(const Vector7d& x, bool reject_boxes) {
    std::vector<Eigen::Vector2d> r;
    std::vector<bool> valid;
    residuals(x, r, valid);
    // Column and row residuals have different spreads (the column midpoint is noisier): one threshold each.
    Eigen::Vector2d threshold;
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double> magnitudes;
      for (std::size_t i = 0; i < r.size(); ++i) {
        if (valid[i] && inlier_[i]) magnitudes.push_back(std::abs(r[i](axis)));
      }
      if (magnitudes.empty()) return;
      const double median = upper_median(std::move(magnitudes));
      threshold(axis) = std::max(config_.min_outlier_px, config_.outlier_sigmas * 1.4826 * median);
      if (!reject_boxes) threshold(axis) = std::numeric_limits<double>::infinity();
      sigma_(axis) = std::max(kMinSigmaPx, 1.4826 * median);
    }
    for (std::size_t i = 0; i < r.size(); ++i) {
      inlier_[i] = valid[i] && std::abs(r[i].x()) <= threshold.x() && std::abs(r[i].y()) <= threshold.y();
    }
  }

  void summarise(const Vector7d& x, Refinement& out) const {
    std::vector<Eigen::Vector2d> r;
    std::vector<bool> valid;
    residuals(x, r, valid);
    double su = 0.0, sv = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!valid[i]) continue;
      ++out.boxes;
      if (!inlier_[i]) continue;
      ++out.inliers;
      su += r[i].x() * r[i].x();
      sv += r[i].y() * r[i].y();
    }
    out.cost = cost(r, valid) / static_cast<double>(std::max<std::size_t>(1, out.inliers));
    if (out.inliers > 0) {
      out.rms_u_px = std::sqrt(su / static_cast<double>(out.inliers));
      out.rms_v_px = std::sqrt(sv / static_cast<double>(out.inliers));
    }
  }

  double cost_at(const Vector7d& x) const {
    std::vector<Eigen::Vector2d> r;
    std::vector<bool> valid;
    residuals(x, r, valid);
    return cost(r, valid);
  }

  // Per-box residuals with the geometry of the footprint that gives the bottom row (the earlier scan).
  std::vector<BoxResidual> report(const Vector7d& x) const {
    std::vector<Eigen::Vector2d> r;
    std::vector<bool> valid;
    std::vector<Prediction> predictions;
    std::vector<Bracket> brackets;
    residuals(x, r, valid, &predictions, &brackets);
    const Pose pose = pose_of(base_, x);
    std::vector<BoxResidual> out;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!valid[i]) continue;
      const RadarFootprint& fp = *flat_[brackets[i].before];
      const Eigen::Vector3d c =
          pose.rotation * waterline_of(fp)[predictions[brackets[i].before].bottom] + pose.translation;
      out.push_back(
          {i, r[i], c.z(), std::atan2(c.x(), c.z()), fp.returns > 0 ? fp.returns : fp.points_m.size()});
    }
    return out;
  }

  std::size_t usable_boxes(const Vector7d& x) const {
    std::vector<Eigen::Vector2d> r;
    std::vector<bool> valid;
    residuals(x, r, valid);
    return static_cast<std::size_t>(std::count(valid.begin(), valid.end(), true));
  }

 private:
  bool jacobian(const RadarFootprint& fp, const Prediction& which, const Vector7d& x,
                Eigen::Matrix<double, 2, kExtrinsicParams>& j) const {
    constexpr double kStepRad = 1e-6, kStepM = 1e-5;
    for (int k = 0; k < kExtrinsicParams; ++k) {
      const double h = k < 3 ? kStepRad : kStepM;
      Vector7d xp = x, xm = x;
      xp(k) += h;
      xm(k) -= h;
      Eigen::Vector2d ap, am;
      if (!anchor_at(fp, which, pose_of(base_, xp), cam_, ap) ||
          !anchor_at(fp, which, pose_of(base_, xm), cam_, am)) {
        return false;
      }
      j.col(k) = (ap - am) / (2.0 * h);
    }
    return true;
  }

  const std::vector<BoxObservation>& boxes_;
  Intrinsics cam_;
  Pose base_;
  std::int64_t base_offset_ns_;
  RefinementConfig config_;
  std::map<int, Track> tracks_;
  std::vector<const RadarFootprint*> flat_;
  std::vector<bool> inlier_;
  std::vector<bool> support_;        // boxes that count in the cost (restrict_support)
  Eigen::Vector2d sigma_{1.0, 1.0};  // residual scale of the column and row [px]
};

Status intrinsics_of(const Calibration& intrinsics, Intrinsics& cam) {
  const auto& k = intrinsics.camera_matrix;
  if (!(k[0] > 0.0) || !(k[4] > 0.0)) {
    return error(StatusCode::kInvalidArgument, intrinsics.source + ": camera_matrix: fx and fy must be > 0");
  }
  cam.fx = k[0];
  cam.skew = k[1];
  cam.cx = k[2];
  cam.fy = k[4];
  cam.cy = k[5];
  cam.k1 = intrinsics.distortion[0];
  cam.k2 = intrinsics.distortion[1];
  cam.p1 = intrinsics.distortion[2];
  cam.p2 = intrinsics.distortion[3];
  cam.k3 = intrinsics.distortion[4];
  if (intrinsics.image_width_px > 0 && intrinsics.image_height_px > 0) {
    const double hx = std::max(cam.cx, static_cast<double>(intrinsics.image_width_px) - cam.cx) / cam.fx;
    const double hy = std::max(cam.cy, static_cast<double>(intrinsics.image_height_px) - cam.cy) / cam.fy;
    cam.max_radius2 = kFoldMargin * kFoldMargin * (hx * hx + hy * hy);
  }
  return Status::ok();
}

Status pose_from_matrix(const std::array<double, 16>& m, Pose& pose) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      pose.rotation(i, j) = m[static_cast<std::size_t>(i * 4 + j)];
    pose.translation(i) = m[static_cast<std::size_t>(i * 4 + 3)];
  }
  // Re-orthonormalise (a PnP result is, a hand-typed matrix may be a little off).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(pose.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  pose.rotation = svd.matrixU() * svd.matrixV().transpose();
  if (pose.rotation.determinant() < 0.0) {
    return error(StatusCode::kInvalidArgument, "waterline refinement: the initial extrinsic is a reflection");
  }
  return Status::ok();
}

}  // namespace

Expected<WaterPlane> fit_water_plane(const std::vector<Eigen::Vector3d>& points_m,
                                     const std::vector<double>& heights_m) {
  if (points_m.size() != heights_m.size() || points_m.size() < 4) {
    return error(StatusCode::kNotFound, "water plane: fewer than 4 points with a comp_height");
  }
  // height = n . p + c, least squares over (n, c).
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Vector4d atb = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    const Eigen::Vector4d a(points_m[i].x(), points_m[i].y(), points_m[i].z(), 1.0);
    ata += a * a.transpose();
    atb += a * heights_m[i];
  }
  // Collinear points, or points that all lie in one plane, leave (n, c) undetermined: refuse rather than
  // return one of the many solutions.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(ata, Eigen::EigenvaluesOnly);
  const Eigen::Vector4d spread = eigen.eigenvalues();
  if (!(spread(0) > 1e-12 * spread(3))) {
    return error(StatusCode::kNotFound,
                 "water plane: the points with a comp_height are collinear or all in one plane; "
                 "cannot fit the plane");
  }
  const Eigen::Vector4d sol = ata.ldlt().solve(atb);
  const double scale = sol.head<3>().norm();
  if (!sol.allFinite() || scale < 0.5 || scale > 2.0) {
    return error(StatusCode::kNotFound, "water plane: degenerate fit of comp_height against x, y, z");
  }
  WaterPlane plane;
  plane.up = sol.head<3>() / scale;
  plane.radar_height_m = sol(3) / scale;
  return plane;
}

Eigen::Vector3d drop_to_water(const WaterPlane& plane, const Eigen::Vector3d& point_m) {
  return point_m - (plane.up.dot(point_m) + plane.radar_height_m) * plane.up;
}

std::array<Eigen::Vector3d, 4> FootprintRectangle::corners(double scale) const {
  const Eigen::Vector3d a = scale * half_extent_m[0] * axes[0];
  const Eigen::Vector3d b = scale * half_extent_m[1] * axes[1];
  return {centre + a + b, centre + a - b, centre - a - b, centre - a + b};
}

FootprintRectangle fit_footprint_rectangle(const WaterPlane& plane,
                                           const std::vector<Eigen::Vector3d>& points_m, bool edge_fit,
                                           double collapse_m, RectangleCriterion criterion) {
  constexpr int kMinEdgePoints = 3;
  FootprintRectangle rect;
  if (points_m.empty()) return rect;
  // In-plane basis.
  const Eigen::Vector3d& n = plane.up;
  const Eigen::Vector3d seed = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (seed - seed.dot(n) * n).normalized();
  const Eigen::Vector3d e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> q;
  q.reserve(points_m.size());
  for (const auto& p : points_m)
    q.emplace_back(p.dot(e1), p.dot(e2));
  struct Extent {
    double cost = std::numeric_limits<double>::infinity();  // the criterion's
    double angle = 0.0;
    Eigen::Vector2d lo, hi;
  };
  const auto extent_at = [&](double angle) {
    Extent e;
    const Eigen::Vector2d a(std::cos(angle), std::sin(angle)), b(-std::sin(angle), std::cos(angle));
    e.lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    e.hi = -e.lo;
    for (const auto& p : q) {
      const Eigen::Vector2d c(a.dot(p), b.dot(p));
      e.lo = e.lo.cwiseMin(c);
      e.hi = e.hi.cwiseMax(c);
    }
    e.cost = (e.hi - e.lo).prod();
    e.angle = angle;
    if (criterion == RectangleCriterion::kEdgeVariance) {
      // Distances to the nearest edge, split by the axis of that edge; the sum of the two variances.
      std::array<double, 2> sum{0, 0}, sum2{0, 0};
      std::array<int, 2> count{0, 0};
      for (const auto& p : q) {
        const Eigen::Vector2d c(a.dot(p), b.dot(p));
        const double d1 = std::min(c.x() - e.lo.x(), e.hi.x() - c.x());
        const double d2 = std::min(c.y() - e.lo.y(), e.hi.y() - c.y());
        const std::size_t axis = d1 <= d2 ? 0 : 1;
        const double d = axis == 0 ? d1 : d2;
        sum[axis] += d;
        sum2[axis] += d * d;
        ++count[axis];
      }
      e.cost = 0.0;
      for (std::size_t axis = 0; axis < 2; ++axis) {
        if (count[axis] == 0) continue;
        const double mean = sum[axis] / count[axis];
        e.cost += sum2[axis] / count[axis] - mean * mean;
      }
    }
    return e;
  };
  // Coarse 2 deg grid over a quarter turn, then 0.2 deg around the best.
  using geometry::kDegToRad;
  Extent best;
  for (int k = 0; k < 45; ++k) {
    const Extent e = extent_at(2.0 * k * kDegToRad);
    if (e.cost < best.cost) best = e;
  }
  const double coarse = best.angle;
  for (int k = -10; k <= 10; ++k) {
    const Extent e = extent_at(coarse + 0.2 * k * kDegToRad);
    if (e.cost < best.cost) best = e;
  }
  const Eigen::Vector2d a(std::cos(best.angle), std::sin(best.angle));
  const Eigen::Vector2d b(-std::sin(best.angle), std::cos(best.angle));
  if (edge_fit) {
    // Each edge at the mean offset of the points nearest to it (unbiased across the face, where the extreme
    // point is biased outwards by the noise); an axis thinner than collapse_m is one face: its mean.
    std::array<double, 4> sum{0, 0, 0, 0};
    std::array<int, 4> count{0, 0, 0, 0};
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : q) {
      const Eigen::Vector2d c(a.dot(p), b.dot(p));
      mean += c;
      const std::array<double, 4> d{c.x() - best.lo.x(), best.hi.x() - c.x(), c.y() - best.lo.y(),
                                    best.hi.y() - c.y()};
      const auto k = static_cast<std::size_t>(std::min_element(d.begin(), d.end()) - d.begin());
      sum[k] += k < 2 ? c.x() : c.y();
      ++count[k];
    }
    mean /= static_cast<double>(q.size());
    for (int axis = 0; axis < 2; ++axis) {
      double& lo = axis == 0 ? best.lo.x() : best.lo.y();
      double& hi = axis == 0 ? best.hi.x() : best.hi.y();
      if (hi - lo < collapse_m) {
        lo = hi = mean(axis);
        continue;
      }
      const auto k_lo = static_cast<std::size_t>(2 * axis), k_hi = k_lo + 1;
      if (count[k_lo] >= kMinEdgePoints) lo = sum[k_lo] / count[k_lo];
      if (count[k_hi] >= kMinEdgePoints) hi = sum[k_hi] / count[k_hi];
      if (hi < lo) lo = hi = 0.5 * (lo + hi);
    }
  }
  const Eigen::Vector2d mid = 0.5 * (best.lo + best.hi);
  const Eigen::Vector2d centre2 = mid.x() * a + mid.y() * b;
  // Keep the plane offset of the points (they lie on the plane).
  const double offset = points_m.front().dot(n);
  rect.centre = centre2.x() * e1 + centre2.y() * e2 + offset * n;
  rect.axes = {a.x() * e1 + a.y() * e2, b.x() * e1 + b.y() * e2};
  rect.half_extent_m = {0.5 * (best.hi.x() - best.lo.x()), 0.5 * (best.hi.y() - best.lo.y())};
  return rect;
}

std::vector<Eigen::Vector3d> accumulate_footprint(const std::vector<ScanFootprint>& scans, std::size_t k,
                                                  std::int64_t half_window_ns) {
  if (k >= scans.size()) return {};
  const ScanFootprint& target = scans[k];
  std::size_t first = k, last = k;
  while (first > 0 && target.stamp_ns - scans[first - 1].stamp_ns <= half_window_ns)
    --first;
  while (last + 1 < scans.size() && scans[last + 1].stamp_ns - target.stamp_ns <= half_window_ns)
    ++last;
  if (first == last) return target.points_m;
  // Levelled frame of a scan: its plane normal turned onto +z (the smallest rotation, so no yaw is added).
  const auto levelling = [](const WaterPlane& plane) {
    return Eigen::Quaterniond::FromTwoVectors(plane.up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  };
  struct Levelled {
    double t_s = 0.0;
    Eigen::Matrix3d rotation;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  };
  std::vector<Levelled> window;
  for (std::size_t j = first; j <= last; ++j) {
    Levelled l;
    l.t_s = 1e-9 * static_cast<double>(scans[j].stamp_ns - target.stamp_ns);
    l.rotation = levelling(scans[j].plane);
    for (const auto& p : scans[j].points_m)
      l.centroid += (l.rotation * p).head<2>();
    if (!scans[j].points_m.empty()) l.centroid /= static_cast<double>(scans[j].points_m.size());
    window.push_back(l);
  }
  // Theil-Sen velocity: the median of the pairwise slopes, per axis (a scan whose cluster took a neighbour's
  // points does not tilt it).
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<double> slopes;
    for (std::size_t a = 0; a < window.size(); ++a) {
      for (std::size_t b = a + 1; b < window.size(); ++b) {
        const double dt = window[b].t_s - window[a].t_s;
        if (dt > 1e-6) slopes.push_back((window[b].centroid(axis) - window[a].centroid(axis)) / dt);
      }
    }
    if (slopes.empty()) continue;
    velocity(axis) = upper_median(std::move(slopes));
  }
  const Eigen::Matrix3d back = levelling(target.plane).transpose();
  const double height = -target.plane.radar_height_m;  // levelled z of scan k's water plane
  std::vector<Eigen::Vector3d> out;
  for (std::size_t j = first; j <= last; ++j) {
    const Levelled& l = window[j - first];
    for (const auto& p : scans[j].points_m) {
      Eigen::Vector3d q = l.rotation * p;
      q.head<2>() -= velocity * l.t_s;
      q.z() = height;
      out.push_back(back * q);
    }
  }
  return out;
}

Expected<Refinement> refine_waterline(const std::vector<RadarFootprint>& footprints,
                                      const std::vector<BoxObservation>& boxes, const Calibration& intrinsics,
                                      const std::array<double, 16>& initial_radar_to_camera,
                                      std::int64_t initial_offset_ns, const RefinementConfig& config) {
  if (!(config.huber_sigmas > 0.0) || !(config.outlier_sigmas > 0.0) || config.rounds < 1 ||
      config.max_iterations < 1 || config.max_interpolation_gap_ns <= 0 || config.max_offset_step_ns < 0 ||
      config.min_points < 1 || config.min_boxes < 8) {
    return error(StatusCode::kInvalidArgument,
                 "waterline refinement config: need huber_sigmas > 0, outlier_sigmas > 0, rounds >= 1, "
                 "max_iterations >= 1, max_interpolation_gap > 0, max_offset_step >= 0, min_points >= 1, "
                 "min_boxes >= 8");
  }
  Intrinsics cam;
  USVT_RETURN_IF_ERROR(intrinsics_of(intrinsics, cam));
  Pose base;
  USVT_RETURN_IF_ERROR(pose_from_matrix(initial_radar_to_camera, base));

  Problem problem(footprints, boxes, cam, base, initial_offset_ns, config);
  Vector7d x = Vector7d::Zero();
  x.segment<3>(3) = base.translation;
  const std::size_t usable = problem.usable_boxes(x);
  if (usable < config.min_boxes) {
    return error(StatusCode::kNotFound, "waterline refinement: " + std::to_string(usable) + " of " +
                                            std::to_string(boxes.size()) +
                                            " boxes have a radar footprint to compare with (need " +
                                            std::to_string(config.min_boxes) + ")");
  }
  Refinement out;
  problem.rescale(x, false);
  out.iterations += problem.solve(x, false);
  problem.rescale(x, true);
  if (config.offset_search_ns > 0 && config.offset_search_step_ns > 0) {
    // Profile over the offset: the extrinsic solved with the offset held at each grid point, then a finer
    // grid around the best. The joint solve alone can stall in a shallow local minimum of the offset.
    const double step_ms = static_cast<double>(config.offset_search_step_ns) / kNsPerMs;
    const double half_ms = static_cast<double>(config.offset_search_ns) / kNsPerMs;
    Vector7d best = x;
    double best_cost = problem.cost_at(x);
    const auto search = [&](double centre_ms, double half_width_ms, double step) {
      const Vector7d from = best;
      std::vector<double> grid;
      for (double d = centre_ms - half_width_ms; d <= centre_ms + half_width_ms + 1e-9; d += step)
        grid.push_back(d);
      if (config.offset_profile_common_support) {
        problem.restrict_support(from, grid);
        best_cost = problem.cost_at(best);
      }
      for (const double d : grid) {
        Vector7d candidate = from;
        candidate(6) = d;
        out.iterations += problem.solve(candidate, true);
        const double c = problem.cost_at(candidate);
        if (c < best_cost) {
          best_cost = c;
          best = candidate;
        }
      }
    };
    search(x(6), half_ms, step_ms);
    search(best(6), step_ms, 0.25 * step_ms);
    problem.restrict_support(best, {});
    x = best;
  }
  for (int round = 1; round < config.rounds; ++round) {
    out.iterations += problem.solve(x, false);
    problem.rescale(x, true);
  }
  out.iterations += problem.solve(x, false);
  problem.summarise(x, out);
  if (out.inliers < config.min_boxes) {
    return error(StatusCode::kNotFound, "waterline refinement: only " + std::to_string(out.inliers) +
                                            " boxes left after outlier rejection (need " +
                                            std::to_string(config.min_boxes) + ")");
  }
  const Pose final_pose = pose_of(base, x);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      out.radar_to_camera[static_cast<std::size_t>(i * 4 + j)] = final_pose.rotation(i, j);
    out.radar_to_camera[static_cast<std::size_t>(i * 4 + 3)] = final_pose.translation(i);
  }
  out.radar_to_camera[15] = 1.0;
  out.time_offset_ns = problem.offset_ns(x);
  if (config.log_result) {
    log::get().info(
        "waterline refinement: offset {} ns, {} of {} boxes inliers, rms u {:.3f} px, v {:.3f} px, "
        "{} iterations",
        out.time_offset_ns, out.inliers, out.boxes, out.rms_u_px, out.rms_v_px, out.iterations);
  }
  return out;
}

}  // namespace usvt::calib

namespace usvt::calib {

Expected<std::vector<BoxResidual>> waterline_residuals(const std::vector<RadarFootprint>& footprints,
                                                       const std::vector<BoxObservation>& boxes,
                                                       const Calibration& intrinsics,
                                                       const std::array<double, 16>& radar_to_camera,
                                                       std::int64_t offset_ns,
                                                       const RefinementConfig& config) {
  Intrinsics cam;
  USVT_RETURN_IF_ERROR(intrinsics_of(intrinsics, cam));
  Pose base;
  USVT_RETURN_IF_ERROR(pose_from_matrix(radar_to_camera, base));
  const Problem problem(footprints, boxes, cam, base, offset_ns, config);
  Vector7d x = Vector7d::Zero();
  x.segment<3>(3) = base.translation;
  return problem.report(x);
}

}  // namespace usvt::calib
