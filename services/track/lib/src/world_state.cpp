#include "usvt/track/world_state.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace usvt::track {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;
constexpr double kInitialVelocityStdMps = 5.0;  // a boat's speed is unknown at its first cluster

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

Vec4 state_of(const WorldFilter& f) {
  return Eigen::Map<const Vec4>(f.x.data());
}
Mat4 cov_of(const WorldFilter& f) {
  return Eigen::Map<const Mat4>(f.p.data());
}
void store(WorldFilter& f, const Vec4& x, const Mat4& p) {
  Eigen::Map<Vec4>(f.x.data()) = x;
  Eigen::Map<Mat4>(f.p.data()) = 0.5 * (p + p.transpose());
}

double seconds_between(std::uint32_t from, std::uint32_t to, double rate_hz) {
  const double steps = to > from ? static_cast<double>(to - from) : 0.0;
  return rate_hz > 0.0 ? steps / rate_hz : steps;
}

double centroid_variance(double range_m, const FusionConfig& c) {
  const double s =
      std::max(c.centroid_noise_m, c.centroid_noise_frac * (std::isfinite(range_m) ? range_m : 0.0));
  return s * s;
}

// Constant-velocity prediction over dt with white acceleration noise.
void predict(Vec4& x, Mat4& p, double dt, const FusionConfig& c) {
  if (!(dt > 0.0)) return;
  Mat4 f = Mat4::Identity();
  f(0, 2) = dt;
  f(1, 3) = dt;
  const double q = c.accel_noise_mps2 * c.accel_noise_mps2;
  const double a = 0.25 * dt * dt * dt * dt * q, b = 0.5 * dt * dt * dt * q, d = dt * dt * q;
  Mat4 noise = Mat4::Zero();
  noise(0, 0) = noise(1, 1) = a;
  noise(0, 2) = noise(2, 0) = noise(1, 3) = noise(3, 1) = b;
  noise(2, 2) = noise(3, 3) = d;
  x = f * x;
  p = f * p * f.transpose() + noise;
}

void start(WorldFilter& f, const std::array<double, 2>& xy, double range_m, std::uint32_t step,
           StateFrame frame, const FusionConfig& c) {
  const double r = centroid_variance(range_m, c);
  const double v = kInitialVelocityStdMps * kInitialVelocityStdMps;
  Vec4 x(xy[0], xy[1], 0.0, 0.0);
  Mat4 p = Vec4(r, r, v, v).asDiagonal();
  store(f, x, p);
  f.frame = frame;
  f.step = step;
  f.updates = 1;
  f.misses = 0;
  f.range_m = range_m;
}

}  // namespace

FrameGeometry frame_geometry(const EgoPose& ego, double radar_yaw_in_body_deg) {
  FrameGeometry g;
  if (!(ego.position_valid && ego.attitude_valid) || !std::isfinite(ego.east_m) ||
      !std::isfinite(ego.north_m) || !std::isfinite(ego.yaw_deg))
    return g;
  g.frame = StateFrame::kEnu;
  g.east_m = ego.east_m;
  g.north_m = ego.north_m;
  g.up_m = std::isfinite(ego.up_m) ? ego.up_m : 0.0;
  // body -> ENU turns by 90 deg - yaw (yaw clockwise from north); radar -> body by radar_yaw_in_body.
  const double a = (90.0 - ego.yaw_deg + radar_yaw_in_body_deg) * kDegToRad;
  g.cos_a = std::cos(a);
  g.sin_a = std::sin(a);
  if (ego.origin_valid && std::isfinite(ego.origin_latitude_deg) && std::isfinite(ego.origin_longitude_deg))
    g.enu.emplace(ego.origin_latitude_deg, ego.origin_longitude_deg,
                  std::isfinite(ego.origin_altitude_m) ? ego.origin_altitude_m : 0.0);
  return g;
}

std::array<double, 2> to_state_frame(const FrameGeometry& geo, double x_m, double y_m) {
  if (geo.frame != StateFrame::kEnu) return {x_m, y_m};
  return {geo.east_m + geo.cos_a * x_m - geo.sin_a * y_m, geo.north_m + geo.sin_a * x_m + geo.cos_a * y_m};
}

double world_filter_distance(const WorldFilter& f, const std::array<double, 2>& xy, double range_m,
                             std::uint32_t step, double rate_hz, StateFrame frame,
                             const FusionConfig& config) {
  if (f.frame == StateFrame::kNone || f.frame != frame || f.updates < 2) return -1.0;
  Vec4 x = state_of(f);
  Mat4 p = cov_of(f);
  predict(x, p, seconds_between(f.step, step, rate_hz), config);
  const Eigen::Vector2d innovation(xy[0] - x(0), xy[1] - x(1));
  Eigen::Matrix2d s = p.topLeftCorner<2, 2>();
  s.diagonal().array() += centroid_variance(range_m, config);
  const double d = innovation.dot(s.ldlt().solve(innovation));
  return std::isfinite(d) ? d : -1.0;
}

bool world_filter_observe(WorldFilter& f, const std::array<double, 2>& xy, double range_m, std::uint32_t step,
                          double rate_hz, StateFrame frame, const FusionConfig& config) {
  if (!std::isfinite(xy[0]) || !std::isfinite(xy[1])) return false;
  if (f.frame == StateFrame::kNone || f.frame != frame) {
    start(f, xy, range_m, step, frame, config);
    return true;
  }
  const double d = world_filter_distance(f, xy, range_m, step, rate_hz, frame, config);
  if (d > config.position_gate_chi2) {
    if (++f.misses < config.position_reset_misses) return false;
    start(f, xy, range_m, step, frame, config);
    return true;
  }
  Vec4 x = state_of(f);
  Mat4 p = cov_of(f);
  predict(x, p, seconds_between(f.step, step, rate_hz), config);
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  Eigen::Matrix2d s = h * p * h.transpose();
  s.diagonal().array() += centroid_variance(range_m, config);
  const Eigen::Matrix<double, 4, 2> gain = p * h.transpose() * s.inverse();
  x += gain * (Eigen::Vector2d(xy[0], xy[1]) - h * x);
  p = (Mat4::Identity() - gain * h) * p;
  store(f, x, p);
  f.step = std::max(f.step, step);
  f.range_m = range_m;
  ++f.updates;
  f.misses = 0;
  return true;
}

void world_filter_fill(const WorldFilter& f, std::uint32_t step, double rate_hz, const FrameGeometry& geo,
                       const FusionConfig& config, TrackWorld& out) {
  out = TrackWorld{};
  if (f.frame != StateFrame::kEnu || f.updates < 2) return;
  const double age = seconds_between(f.step, step, rate_hz);
  if (age > config.coast_max_s + 1e-9) return;
  Vec4 x = state_of(f);
  Mat4 p = cov_of(f);
  predict(x, p, age, config);
  out.valid = true;
  out.east_m = x(0);
  out.north_m = x(1);
  out.velocity_east_mps = x(2);
  out.velocity_north_mps = x(3);
  out.speed_mps = std::hypot(x(2), x(3));
  const double course = std::atan2(x(2), x(3)) * kRadToDeg;  // clockwise from north
  out.course_deg = course < 0.0 ? course + 360.0 : course;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> position(p.topLeftCorner<2, 2>().eval());
  const double bias = std::max(config.centroid_bias_m, config.centroid_bias_frac * f.range_m);
  out.position_std_m = std::sqrt(std::max(0.0, position.eigenvalues().maxCoeff()) + bias * bias);
  const Eigen::Matrix2d pv = p.bottomRightCorner<2, 2>();
  if (out.speed_mps > 1e-6) {
    const Eigen::Vector2d along(x(2) / out.speed_mps, x(3) / out.speed_mps);
    const Eigen::Vector2d across(-along.y(), along.x());
    out.speed_std_mps = std::sqrt(std::max(0.0, along.dot(pv * along)));
    const double lateral = std::sqrt(std::max(0.0, across.dot(pv * across)));
    out.course_std_deg = std::min(180.0, std::atan2(lateral, out.speed_mps) * kRadToDeg);
  } else {
    out.speed_std_mps = std::sqrt(std::max(0.0, 0.5 * pv.trace()));
    out.course_std_deg = 180.0;
  }
  if (geo.enu) {
    const geometry::Geodetic g = geo.enu->to_geodetic(Eigen::Vector3d(x(0), x(1), geo.up_m));
    out.geodetic_valid = true;
    out.latitude_deg = g.latitude_deg;
    out.longitude_deg = g.longitude_deg;
  }
}

}  // namespace usvt::track
