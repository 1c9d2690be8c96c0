#include "usvt/sync/ego_pose.hpp"

#include <algorithm>
#include <cmath>

#include "usvt/geometry/angles.hpp"
namespace usvt::sync {

namespace {

using geometry::kDegToRad;
using geometry::kRadToDeg;

template <typename Sample>
typename std::vector<Sample>::const_iterator first_not_before(const std::vector<Sample>& samples,
                                                              std::int64_t stamp_ns) {
  return std::lower_bound(samples.begin(), samples.end(), stamp_ns,
                          [](const Sample& s, std::int64_t t) { return s.stamp_ns < t; });
}

template <typename Sample>
void insert_sorted(std::vector<Sample>& samples, Sample sample) {
  if (samples.empty() || samples.back().stamp_ns < sample.stamp_ns) {
    samples.push_back(std::move(sample));
    return;
  }
  auto it = first_not_before(samples, sample.stamp_ns);
  samples.insert(samples.begin() + (it - samples.cbegin()), std::move(sample));
}

template <typename Sample>
bool has_stamp(const std::vector<Sample>& samples, std::int64_t stamp_ns) {
  auto it = first_not_before(samples, stamp_ns);
  return it != samples.end() && it->stamp_ns == stamp_ns;
}

// Which samples to use for a value at stamp_ns.
struct Bracket {
  int before = -1;           // index of the sample at or before the stamp, -1 none
  int after = -1;            // index of the sample at or after the stamp, -1 none
  bool interpolate = false;  // both present and close enough
  int nearest = -1;          // extrapolation source when !interpolate
};

template <typename Sample>
Bracket bracket(const std::vector<Sample>& samples, std::int64_t stamp_ns, std::int64_t max_gap_ns) {
  Bracket b;
  if (samples.empty()) return b;
  auto it = first_not_before(samples, stamp_ns);
  const int index = static_cast<int>(it - samples.begin());
  if (it != samples.end() && it->stamp_ns == stamp_ns) {
    b.before = b.after = index;
    b.interpolate = true;
    return b;
  }
  if (index > 0) b.before = index - 1;
  if (index < static_cast<int>(samples.size())) b.after = index;
  if (b.before >= 0 && b.after >= 0 &&
      samples[static_cast<std::size_t>(b.after)].stamp_ns -
              samples[static_cast<std::size_t>(b.before)].stamp_ns <=
          max_gap_ns) {
    b.interpolate = true;
    return b;
  }
  if (b.before < 0) {
    b.nearest = b.after;
  } else if (b.after < 0) {
    b.nearest = b.before;
  } else {
    const std::int64_t to_before = stamp_ns - samples[static_cast<std::size_t>(b.before)].stamp_ns;
    const std::int64_t to_after = samples[static_cast<std::size_t>(b.after)].stamp_ns - stamp_ns;
    b.nearest = to_before <= to_after ? b.before : b.after;
  }
  return b;
}

double fraction(std::int64_t t0, std::int64_t t1, std::int64_t t) {
  if (t1 == t0) return 0.0;
  return static_cast<double>(t - t0) / static_cast<double>(t1 - t0);
}

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

}  // namespace

Eigen::Quaterniond attitude_to_quaternion(double yaw_deg, double pitch_deg, double roll_deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd((90.0 - yaw_deg) * kDegToRad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(-pitch_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll_deg * kDegToRad, Eigen::Vector3d::UnitX()));
}

void quaternion_to_attitude(const Eigen::Quaterniond& body_to_enu, double& yaw_deg, double& pitch_deg,
                            double& roll_deg) {
  // R = Rz(a) Ry(b) Rx(c): R(2,0) = -sin b, R(2,1) = cos b sin c, R(2,2) = cos b cos c, R(1,0) = sin a cos b,
  // R(0,0) = cos a cos b.
  const Eigen::Matrix3d r = body_to_enu.normalized().toRotationMatrix();
  const double b = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double c = std::atan2(r(2, 1), r(2, 2));
  const double a = std::atan2(r(1, 0), r(0, 0));
  yaw_deg = wrap_0_360(90.0 - a * kRadToDeg);
  pitch_deg = -b * kRadToDeg;
  roll_deg = c * kRadToDeg;
}

double wrap_0_360(double angle_deg) {
  double wrapped = std::fmod(angle_deg, 360.0);
  if (wrapped < 0.0) wrapped += 360.0;
  if (wrapped >= 360.0) wrapped -= 360.0;
  return wrapped;
}

double angle_difference_deg(double a_deg, double b_deg) {
  double d = std::fmod(a_deg - b_deg, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

EgoPoseEstimator::EgoPoseEstimator(const SyncConfig& config) : config_(config) {}

bool EgoPoseEstimator::add_gps(const GpsFix& fix) {
  if (!fix.valid || !std::isfinite(fix.latitude_deg) || !std::isfinite(fix.longitude_deg) ||
      !std::isfinite(fix.altitude_m) || std::abs(fix.latitude_deg) > 90.0 ||
      std::abs(fix.longitude_deg) > 360.0) {
    return false;
  }
  if (!anchor_) anchor_.emplace(fix.latitude_deg, fix.longitude_deg, fix.altitude_m);
  GpsSample s;
  s.stamp_ns = fix.stamp_ns;
  s.enu_m = anchor_->to_enu(fix.latitude_deg, fix.longitude_deg, fix.altitude_m);
  s.speed_mps = std::isfinite(fix.ground_speed_mps) ? fix.ground_speed_mps : 0.0;
  s.course_deg = std::isfinite(fix.true_heading_deg) ? fix.true_heading_deg : 0.0;
  insert_sorted(gps_, s);
  if (gps_.size() > config_.max_pose_samples) gps_.erase(gps_.begin());
  return true;
}

bool EgoPoseEstimator::add_imu(const ImuSample& sample) {
  if (!std::isfinite(sample.yaw_deg) || !std::isfinite(sample.pitch_deg) || !std::isfinite(sample.roll_deg)) {
    return false;
  }
  ImuEntry e;
  e.stamp_ns = sample.stamp_ns;
  e.body_to_enu = attitude_to_quaternion(sample.yaw_deg, sample.pitch_deg, sample.roll_deg);
  for (int i = 0; i < 3; ++i) {
    const double v = sample.linear_velocity_mps[i];
    e.body_velocity_mps[i] = std::isfinite(v) ? v : 0.0;
  }
  e.rate_valid = true;
  for (int i = 0; i < 3; ++i) {
    e.body_rate_radps[i] = sample.angular_velocity_radps[i];
    e.rate_valid = e.rate_valid && std::isfinite(sample.angular_velocity_radps[i]);
  }
  if (!e.rate_valid) e.body_rate_radps.setZero();
  insert_sorted(imu_, e);
  if (imu_.size() > config_.max_pose_samples) imu_.erase(imu_.begin());
  return true;
}

bool EgoPoseEstimator::has_gps_stamp(std::int64_t stamp_ns) const {
  return has_stamp(gps_, stamp_ns);
}
bool EgoPoseEstimator::has_imu_stamp(std::int64_t stamp_ns) const {
  return has_stamp(imu_, stamp_ns);
}

namespace {
void set_rates(EgoPose& pose, const Eigen::Vector3d& rate_radps) {
  for (int i = 0; i < 3; ++i)
    pose.angular_velocity_radps[i] = rate_radps[i];
  pose.rates_valid = true;
}
}  // namespace

bool EgoPoseEstimator::estimate_attitude(std::int64_t stamp_ns, PoseEstimate& out) const {
  const Bracket b = bracket(imu_, stamp_ns, config_.max_interpolation_gap_ns);
  if (b.before < 0 && b.after < 0) return false;
  if (b.interpolate) {
    const ImuEntry& s0 = imu_[static_cast<std::size_t>(b.before)];
    const ImuEntry& s1 = imu_[static_cast<std::size_t>(b.after)];
    // Eigen's slerp takes the shorter arc, so headings across north (359 -> 1 deg) pass through 0.
    const double f = fraction(s0.stamp_ns, s1.stamp_ns, stamp_ns);
    out.body_to_enu = s0.body_to_enu.slerp(f, s1.body_to_enu);
    if (s0.rate_valid && s1.rate_valid)
      set_rates(out.pose, (1.0 - f) * s0.body_rate_radps + f * s1.body_rate_radps);
  } else {
    const ImuEntry& s = imu_[static_cast<std::size_t>(b.nearest)];
    if (std::llabs(stamp_ns - s.stamp_ns) > config_.max_extrapolation_ns) return false;
    out.body_to_enu = s.body_to_enu;  // held
    if (s.rate_valid) set_rates(out.pose, s.body_rate_radps);
    out.extrapolated = true;
  }
  quaternion_to_attitude(out.body_to_enu, out.pose.yaw_deg, out.pose.pitch_deg, out.pose.roll_deg);
  out.pose.attitude_valid = true;
  return true;
}

bool EgoPoseEstimator::estimate_velocity(std::int64_t stamp_ns, PoseEstimate& out,
                                         Eigen::Vector3d& velocity) const {
  switch (config_.velocity_source) {
    case VelocitySource::kGpsSpeed: {
      const Bracket b = bracket(gps_, stamp_ns, config_.max_interpolation_gap_ns);
      if (b.before < 0 && b.after < 0) return false;
      double speed = 0.0, course = 0.0;
      if (b.interpolate) {
        const GpsSample& s0 = gps_[static_cast<std::size_t>(b.before)];
        const GpsSample& s1 = gps_[static_cast<std::size_t>(b.after)];
        const double f = fraction(s0.stamp_ns, s1.stamp_ns, stamp_ns);
        speed = s0.speed_mps + f * (s1.speed_mps - s0.speed_mps);
        course = s0.course_deg + f * angle_difference_deg(s1.course_deg, s0.course_deg);
      } else {
        const GpsSample& s = gps_[static_cast<std::size_t>(b.nearest)];
        if (std::llabs(stamp_ns - s.stamp_ns) > config_.max_extrapolation_ns) return false;
        speed = s.speed_mps;
        course = s.course_deg;
        out.extrapolated = true;
      }
      velocity = {speed * std::sin(course * kDegToRad), speed * std::cos(course * kDegToRad), 0.0};
      return true;
    }
    case VelocitySource::kGpsPosition: {
      const std::int64_t half = config_.gps_velocity_window_ns / 2;
      auto first = first_not_before(gps_, stamp_ns - half);
      // Least-squares slope of position over time within the window.
      double n = 0.0, st = 0.0, stt = 0.0;
      Eigen::Vector3d sp = Eigen::Vector3d::Zero(), stp = Eigen::Vector3d::Zero();
      std::int64_t lo = 0, hi = 0;
      for (auto it = first; it != gps_.end() && it->stamp_ns <= stamp_ns + half; ++it) {
        const double t = seconds(it->stamp_ns - stamp_ns);
        if (n == 0.0) lo = it->stamp_ns;
        hi = it->stamp_ns;
        n += 1.0;
        st += t;
        stt += t * t;
        sp += it->enu_m;
        stp += t * it->enu_m;
      }
      const double denominator = n * stt - st * st;
      if (n < 2.0 || denominator <= 1e-12) return false;
      velocity = (n * stp - st * sp) / denominator;
      if (stamp_ns < lo || stamp_ns > hi) out.extrapolated = true;
      return true;
    }
    case VelocitySource::kImu: {
      const Bracket b = bracket(imu_, stamp_ns, config_.max_interpolation_gap_ns);
      if (!out.pose.attitude_valid || (b.before < 0 && b.after < 0)) return false;
      Eigen::Vector3d body = Eigen::Vector3d::Zero();
      if (b.interpolate) {
        const ImuEntry& s0 = imu_[static_cast<std::size_t>(b.before)];
        const ImuEntry& s1 = imu_[static_cast<std::size_t>(b.after)];
        const double f = fraction(s0.stamp_ns, s1.stamp_ns, stamp_ns);
        body = s0.body_velocity_mps + f * (s1.body_velocity_mps - s0.body_velocity_mps);
      } else {
        body = imu_[static_cast<std::size_t>(b.nearest)].body_velocity_mps;
      }
      velocity = out.body_to_enu * body;
      return true;
    }
  }
  return false;
}

bool EgoPoseEstimator::estimate_position(std::int64_t stamp_ns, const Eigen::Vector3d* velocity,
                                         PoseEstimate& out) const {
  const Bracket b = bracket(gps_, stamp_ns, config_.max_interpolation_gap_ns);
  if (b.before < 0 && b.after < 0) return false;
  Eigen::Vector3d p;
  if (b.interpolate) {
    const GpsSample& s0 = gps_[static_cast<std::size_t>(b.before)];
    const GpsSample& s1 = gps_[static_cast<std::size_t>(b.after)];
    p = s0.enu_m + fraction(s0.stamp_ns, s1.stamp_ns, stamp_ns) * (s1.enu_m - s0.enu_m);
  } else {
    const GpsSample& s = gps_[static_cast<std::size_t>(b.nearest)];
    const std::int64_t dt = stamp_ns - s.stamp_ns;
    if (std::llabs(dt) > config_.max_extrapolation_ns) return false;
    p = s.enu_m;
    if (velocity != nullptr) p += seconds(dt) * *velocity;
    out.extrapolated = true;
  }
  out.pose.east_m = p.x();
  out.pose.north_m = p.y();
  out.pose.up_m = p.z();
  out.pose.position_valid = true;
  if (anchor_) {
    out.pose.origin_valid = true;
    out.pose.origin_latitude_deg = anchor_->anchor().latitude_deg;
    out.pose.origin_longitude_deg = anchor_->anchor().longitude_deg;
    out.pose.origin_altitude_m = anchor_->anchor().altitude_m;
  }
  return true;
}

PoseEstimate EgoPoseEstimator::estimate(std::int64_t stamp_ns) const {
  PoseEstimate out;
  out.pose.stamp_ns = stamp_ns;
  estimate_attitude(stamp_ns, out);
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  out.velocity_valid = estimate_velocity(stamp_ns, out, velocity);
  if (out.velocity_valid) {
    out.pose.velocity_east_mps = velocity.x();
    out.pose.velocity_north_mps = velocity.y();
    out.pose.velocity_up_mps = velocity.z();
  }
  estimate_position(stamp_ns, out.velocity_valid ? &velocity : nullptr, out);
  return out;
}

void EgoPoseEstimator::prune_before(std::int64_t stamp_ns) {
  auto prune = [](auto& samples, std::int64_t keep_from_ns, std::size_t cap) {
    auto it = first_not_before(samples, keep_from_ns);
    std::size_t keep_from = static_cast<std::size_t>(it - samples.cbegin());
    if (keep_from > 0) --keep_from;  // the last one before still brackets
    if (samples.size() - keep_from > cap) keep_from = samples.size() - cap;
    samples.erase(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(keep_from));
  };
  std::int64_t gps_keep = stamp_ns;
  if (config_.velocity_source == VelocitySource::kGpsPosition) gps_keep -= config_.gps_velocity_window_ns / 2;
  prune(gps_, gps_keep, config_.max_pose_samples);
  prune(imu_, stamp_ns, config_.max_pose_samples);
}

void EgoPoseEstimator::clear_gps() {
  gps_.clear();
}
void EgoPoseEstimator::clear_imu() {
  imu_.clear();
}

void EgoPoseEstimator::reset() {
  gps_.clear();
  imu_.clear();
  anchor_.reset();
}

}  // namespace usvt::sync
