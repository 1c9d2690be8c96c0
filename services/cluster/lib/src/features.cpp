// Per-cluster features; each one and its uncertainty is described in docs/cluster.md.
#include <algorithm>
#include <cmath>
#include <limits>

#include "usvt/cluster/clusterer.hpp"
#include "usvt/geometry/angles.hpp"

namespace usvt::cluster {
namespace {

using geometry::kPi;
using geometry::kRadToDeg;

double wrap_pi(double a) {
  while (a > kPi)
    a -= 2.0 * kPi;
  while (a <= -kPi)
    a += 2.0 * kPi;
  return a;
}

void horizontal_extent(const std::vector<RadarPoint>& points, const std::vector<std::uint32_t>& members,
                       double cx, double cy, RadarCluster& c) {
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (const std::uint32_t i : members) {
    const double dx = points[i].x_m - cx;
    const double dy = points[i].y_m - cy;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  // Principal axis of the horizontal scatter; the box is aligned with it.
  const double yaw = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  const double ux = std::cos(yaw), uy = std::sin(yaw);
  double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u, lo_v = lo_u, hi_v = -lo_u;
  for (const std::uint32_t i : members) {
    const double dx = points[i].x_m - cx;
    const double dy = points[i].y_m - cy;
    const double u = dx * ux + dy * uy;
    const double v = -dx * uy + dy * ux;
    lo_u = std::min(lo_u, u);
    hi_u = std::max(hi_u, u);
    lo_v = std::min(lo_v, v);
    hi_v = std::max(hi_v, v);
  }
  c.extent_length_m = hi_u - lo_u;
  c.extent_width_m = hi_v - lo_v;
  c.extent_yaw_deg = yaw * kRadToDeg;
}

void fit_velocity(const std::vector<RadarPoint>& points, const std::vector<std::uint32_t>& members,
                  const ClusterFeatureConfig& config, RadarCluster& c) {
  // Radial velocity source: ego-compensated where the points have it, else raw doppler (relative to ego).
  std::vector<std::uint32_t> used;
  for (const std::uint32_t i : members) {
    if ((points[i].flags & kPointHasCompVelocity) != 0 && std::isfinite(points[i].comp_velocity_mps)) {
      used.push_back(i);
    }
  }
  const bool doppler_only = used.empty();
  if (doppler_only) {
    for (const std::uint32_t i : members) {
      if (std::isfinite(points[i].doppler_mps)) used.push_back(i);
    }
    c.flags |= kClusterDopplerOnly;
  }
  auto radial = [&](std::uint32_t i) {
    return static_cast<double>(doppler_only ? points[i].doppler_mps : points[i].comp_velocity_mps);
  };
  if (used.empty()) {
    c.flags |= kClusterVelocityIllConditioned;
    return;
  }
  double sum_v = 0.0;
  const double centre_az = std::atan2(c.centroid_y_m, c.centroid_x_m);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  double ncc = 0.0, ncs = 0.0, nss = 0.0, bc = 0.0, bs = 0.0;
  for (const std::uint32_t i : used) {
    const double az = std::atan2(static_cast<double>(points[i].y_m), static_cast<double>(points[i].x_m));
    const double rel = wrap_pi(az - centre_az);
    lo = std::min(lo, rel);
    hi = std::max(hi, rel);
    const double co = std::cos(az), si = std::sin(az), v = radial(i);
    sum_v += v;
    ncc += co * co;
    ncs += co * si;
    nss += si * si;
    bc += co * v;
    bs += si * v;
  }
  const auto m = static_cast<double>(used.size());
  c.radial_velocity_mps = sum_v / m;
  c.azimuth_spread_deg = (hi - lo) * kRadToDeg;
  // Condition number of the symmetric 2x2 normal matrix from its eigenvalues.
  const double half_trace = 0.5 * (ncc + nss);
  const double root = std::sqrt(0.25 * (ncc - nss) * (ncc - nss) + ncs * ncs);
  const double lambda_max = half_trace + root;
  const double lambda_min = half_trace - root;
  c.velocity_condition = lambda_min > 0.0 ? lambda_max / lambda_min : std::numeric_limits<double>::infinity();
  if (used.size() < config.velocity_min_points ||
      c.azimuth_spread_deg < config.velocity_min_azimuth_spread_deg ||
      !(c.velocity_condition <= config.velocity_max_condition)) {
    c.flags |= kClusterVelocityIllConditioned;
    return;
  }
  const double det = ncc * nss - ncs * ncs;
  const double vx = (nss * bc - ncs * bs) / det;
  const double vy = (ncc * bs - ncs * bc) / det;
  double rss = 0.0;
  for (const std::uint32_t i : used) {
    const double az = std::atan2(static_cast<double>(points[i].y_m), static_cast<double>(points[i].x_m));
    const double r = radial(i) - (std::cos(az) * vx + std::sin(az) * vy);
    rss += r * r;
  }
  const double sigma2 = rss / (m - 2.0);
  c.velocity_x_mps = vx;
  c.velocity_y_mps = vy;
  c.velocity_cov = {sigma2 * nss / det, -sigma2 * ncs / det, sigma2 * ncc / det};
  c.velocity_residual_mps = std::sqrt(rss / m);
  c.direction_deg = std::atan2(vy, vx) * kRadToDeg;
  c.flags |= kClusterVelocityValid;
}

void image_box(const std::vector<RadarPoint>& points, const std::vector<std::uint32_t>& members,
               const ClusterFeatureConfig& config, RadarCluster& c) {
  double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
  bool any = false;
  for (const std::uint32_t i : members) {
    const RadarPoint& p = points[i];
    if ((p.flags & kPointHasUv) == 0 || (p.flags & (kPointOutsideImage | kPointBehindCamera)) != 0) continue;
    if (!std::isfinite(p.u_px) || !std::isfinite(p.v_px)) continue;
    any = true;
    u0 = std::min(u0, static_cast<double>(p.u_px));
    u1 = std::max(u1, static_cast<double>(p.u_px));
    v0 = std::min(v0, static_cast<double>(p.v_px));
    v1 = std::max(v1, static_cast<double>(p.v_px));
  }
  if (!any) return;
  const double height = std::max(v1 - v0, config.image_box_min_height_px);
  const double top = v0 - config.image_box_expand_top * height;
  const double bottom = std::max(v1, v0 + height) + config.image_box_expand_bottom * height;
  c.image_box = BoxTlwh{u0, top, u1 - u0, bottom - top};
  c.flags |= kClusterImageBoxValid;
}

int class_hint(const RadarCluster& c, const ClusterFeatureConfig& config) {
  if (c.point_count < config.class_hint_min_points) return static_cast<int>(ObjectClass::kNone);
  const double speed = (c.flags & kClusterVelocityValid) != 0 ? std::hypot(c.velocity_x_mps, c.velocity_y_mps)
                                                              : std::fabs(c.radial_velocity_mps);
  if (c.extent_length_m <= config.boat_max_length_m && c.mean_power_db <= config.boat_max_mean_power_db) {
    return static_cast<int>(ObjectClass::kBoat);
  }
  if (speed >= config.vessel_min_speed_mps) return static_cast<int>(ObjectClass::kVessel);
  return static_cast<int>(ObjectClass::kShip);
}

}  // namespace

RadarCluster compute_cluster_features(const std::vector<RadarPoint>& points,
                                      const std::vector<std::uint32_t>& members, int id,
                                      const ClusterFeatureConfig& config) {
  RadarCluster c;
  c.id = id;
  c.point_count = static_cast<std::uint32_t>(members.size());
  if (members.empty()) return c;
  double sx = 0.0, sy = 0.0, sz = 0.0, sp = 0.0;
  double max_power = -std::numeric_limits<double>::infinity();
  for (const std::uint32_t i : members) {
    sx += points[i].x_m;
    sy += points[i].y_m;
    sz += points[i].z_m;
    sp += points[i].power_db;
    max_power = std::max(max_power, static_cast<double>(points[i].power_db));
  }
  const auto n = static_cast<double>(members.size());
  c.centroid_x_m = sx / n;
  c.centroid_y_m = sy / n;
  c.centroid_z_m = sz / n;
  c.range_m = std::sqrt(c.centroid_x_m * c.centroid_x_m + c.centroid_y_m * c.centroid_y_m +
                        c.centroid_z_m * c.centroid_z_m);
  c.azimuth_deg = std::atan2(c.centroid_y_m, c.centroid_x_m) * kRadToDeg;
  c.mean_power_db = sp / n;
  c.max_power_db = max_power;
  horizontal_extent(points, members, c.centroid_x_m, c.centroid_y_m, c);
  fit_velocity(points, members, config, c);
  image_box(points, members, config, c);
  c.class_hint = class_hint(c, config);
  return c;
}

}  // namespace usvt::cluster
