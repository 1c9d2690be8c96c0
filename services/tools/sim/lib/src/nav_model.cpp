#include <algorithm>
#include <cmath>
#include <tuple>

#include "usvt/sim/sensors.hpp"

namespace usvt::sim {

namespace {

constexpr double kPi = Rng::kPi;
constexpr double kRad = kPi / 180.0;
constexpr double kEarthRadiusM = 6378137.0;
constexpr double kMpsToKnots = 1.943844;

double wrap_360(double deg) {
  double d = std::fmod(deg, 360.0);
  if (d < 0.0) d += 360.0;
  return d;
}

std::int64_t stamp(std::int64_t start_ns, double t_s) {
  return start_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

}  // namespace

double heading_from_yaw_deg(const Scenario& s, double yaw_rad) {
  return wrap_360(s.nav.waterway_heading_deg - yaw_rad / kRad);
}

std::pair<double, double> world_to_east_north(const Scenario& s, double x, double y) {
  const double psi = s.nav.waterway_heading_deg * kRad;
  return {x * std::sin(psi) - y * std::cos(psi), x * std::cos(psi) + y * std::sin(psi)};
}

std::pair<double, double> east_north_to_geodetic(const Scenario& s, double east_m, double north_m) {
  const double lat0 = s.nav.origin_latitude_deg, lon0 = s.nav.origin_longitude_deg;
  return {lat0 + north_m / kEarthRadiusM / kRad,
          lon0 + east_m / (kEarthRadiusM * std::cos(lat0 * kRad)) / kRad};
}

std::vector<GpsFix> simulate_gps(const Scenario& s, const World& world, std::int64_t start_ns, Rng& rng) {
  std::vector<GpsFix> fixes;
  const double dt = 1.0 / s.nav.gps_rate_hz;
  constexpr double kCorrelationS = 8.0;
  const double a = std::exp(-dt / kCorrelationS);
  const double b = std::sqrt(1.0 - a * a);
  const double sigma = std::min(s.nav.gps_noise_m, 1.4);
  double err_e = rng.normal(0.0, sigma), err_n = rng.normal(0.0, sigma);
  int satellites = rng.uniform_int(9, 14);
  for (int k = 0;; ++k) {
    const double t = k * dt;
    if (t >= world.duration_s() - 1e-9) break;  // [0, duration)
    const EgoState e = world.ego_at(t);
    err_e = a * err_e + b * rng.normal(0.0, sigma);
    err_n = a * err_n + b * rng.normal(0.0, sigma);
    const double norm = std::hypot(err_e, err_n);
    if (norm > 2.4) {  // the receiver's stated accuracy is < 2.5 m
      err_e *= 2.4 / norm;
      err_n *= 2.4 / norm;
    }
    const auto en = world_to_east_north(s, e.pose.position_m.x(), e.pose.position_m.y());
    GpsFix fix;
    fix.stamp_ns = stamp(start_ns, t);
    std::tie(fix.latitude_deg, fix.longitude_deg) =
        east_north_to_geodetic(s, en.first + err_e, en.second + err_n);
    fix.altitude_m = s.nav.altitude_m + e.pose.position_m.z() + rng.normal(0.0, 0.8);
    if (k % 50 == 0) satellites = std::max(6, std::min(16, satellites + rng.uniform_int(-1, 1)));
    fix.satellites = satellites;
    const double speed = std::hypot(e.velocity_mps.x(), e.velocity_mps.y());
    const double course = std::atan2(e.velocity_mps.y(), e.velocity_mps.x());
    fix.true_heading_deg =
        wrap_360(heading_from_yaw_deg(s, course) + rng.normal(0.0, speed > 0.3 ? 0.5 : 5.0));
    fix.magnetic_heading_deg = wrap_360(fix.true_heading_deg - s.nav.magnetic_declination_deg);
    fix.ground_speed_mps = std::max(0.0, speed + rng.normal(0.0, 0.05));
    fix.valid = true;
    fixes.push_back(fix);
  }
  return fixes;
}

std::vector<ImuSample> simulate_imu(const Scenario& s, const World& world, std::int64_t start_ns, Rng& rng) {
  std::vector<ImuSample> samples;
  const double dt = 1.0 / s.nav.imu_rate_hz;
  const double heading_bias = rng.normal(0.0, 0.3);
  // Earth field in ENU [uT] (mid latitudes, pointing north and down).
  const double decl = s.nav.magnetic_declination_deg * kRad;
  const Eigen::Vector3d field_enu(33.0 * std::sin(decl), 33.0 * std::cos(decl), -36.0);
  const double psi = s.nav.waterway_heading_deg * kRad;
  // ENU -> W: x along the waterway (sin psi, cos psi), y to its left (-cos psi, sin psi).
  Eigen::Matrix3d enu_to_w;
  enu_to_w << std::sin(psi), std::cos(psi), 0.0, -std::cos(psi), std::sin(psi), 0.0, 0.0, 0.0, 1.0;
  const Eigen::Vector3d field_w = enu_to_w * field_enu;
  for (int k = 0;; ++k) {
    const double t = k * dt;
    if (t >= world.duration_s() - 1e-9) break;  // [0, duration)
    const EgoState e = world.ego_at(t);
    const Eigen::Matrix3d r_wb = e.pose.rotation();
    ImuSample sample;
    sample.stamp_ns = stamp(start_ns, t);
    sample.pitch_deg = e.pose.pitch_rad / kRad + rng.normal(0.0, 0.05);
    sample.roll_deg = e.pose.roll_rad / kRad + rng.normal(0.0, 0.05);
    sample.yaw_deg = wrap_360(heading_from_yaw_deg(s, e.pose.yaw_rad) + heading_bias + rng.normal(0.0, 0.2));
    for (int i = 0; i < 3; ++i) {
      sample.angular_velocity_radps[i] = e.angular_velocity_radps[i] + rng.normal(0.0, 0.002);
    }
    const Eigen::Vector3d v_body = r_wb.transpose() * e.velocity_mps;
    const Eigen::Vector3d m_body = r_wb.transpose() * field_w;
    for (int i = 0; i < 3; ++i) {
      sample.linear_velocity_mps[i] = v_body[i] + rng.normal(0.0, 0.02);
      sample.magnetic_field_ut[i] = m_body[i] + rng.normal(0.0, 0.3);
    }
    samples.push_back(sample);
  }
  return samples;
}

}  // namespace usvt::sim
