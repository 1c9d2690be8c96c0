#include <algorithm>
#include <cmath>

#include "usvt/sim/sensors.hpp"

namespace usvt::sim {

namespace {

constexpr double kPi = Rng::kPi;
constexpr double kRad = kPi / 180.0;

double quantise(double value, double step) {
  return std::round(value / step) * step;
}
double clamp(double v, double lo, double hi) {
  return std::min(hi, std::max(lo, v));
}

// Mean L*H of each class (see world.cpp sizes), for the point-count size factor.
constexpr double kMeanSideArea[3] = {32.0 * 7.5, 5.5 * 1.8, 13.0 * 4.2};

// Top of the target's parts above body x (the hull everywhere, superstructure where it spans x).
double height_at(const Target& target, double x) {
  double top = 0.0;
  for (const ShapePart& part : target.parts) {
    double lo = 1e18, hi = -1e18, z = 0.0;
    for (const auto& v : part.vertices) {
      lo = std::min(lo, v.x());
      hi = std::max(hi, v.x());
      z = std::max(z, v.z());
    }
    if (x >= lo - 0.25 && x <= hi + 0.25) top = std::max(top, z);
  }
  return top > 0.0 ? top : target.height_m;
}

// One edge of the deck outline in the body frame, with its outward unit normal.
struct OutlineEdge {
  Eigen::Vector2d from, to, normal;
  double length = 0.0;
};

// The deck outline the camera renders (the hull part's top face, a convex polygon); the hull's bounding
// rectangle when the target has no hull part.
std::vector<OutlineEdge> deck_outline(const Target& target) {
  std::vector<Eigen::Vector2d> corners;
  if (!target.parts.empty() && target.parts.front().vertices.size() >= 6) {
    const auto& v = target.parts.front().vertices;
    double deck = -1e18;
    for (const auto& q : v)
      deck = std::max(deck, q.z());
    for (const auto& q : v)
      if (q.z() >= deck - 1e-9) corners.emplace_back(q.x(), q.y());
  }
  if (corners.size() < 3) {
    const double hl = 0.5 * target.length_m, hw = 0.5 * target.width_m;
    corners = {{-hl, -hw}, {hl, -hw}, {hl, hw}, {-hl, hw}};
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& c : corners)
    centre += c;
  centre /= static_cast<double>(corners.size());
  std::vector<OutlineEdge> edges;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    OutlineEdge e;
    e.from = corners[i];
    e.to = corners[(i + 1) % corners.size()];
    const Eigen::Vector2d d = e.to - e.from;
    e.length = d.norm();
    if (e.length < 1e-9) continue;
    e.normal = Eigen::Vector2d(d.y(), -d.x()) / e.length;
    if (e.normal.dot(0.5 * (e.from + e.to) - centre) < 0.0) e.normal = -e.normal;
    edges.push_back(e);
  }
  return edges;
}

}  // namespace

std::vector<RadarScanTime> radar_schedule(const Scenario& s) {
  std::vector<RadarScanTime> out;
  const std::uint32_t frames = s.frame_count();
  const double last_t = static_cast<double>(frames - 1) / s.camera.fps;
  constexpr double kPhaseS = 0.011;
  std::uint32_t previous = 0;
  for (int k = 0;; ++k) {
    const double t = kPhaseS + static_cast<double>(k) / s.radar.rate_hz;
    if (t > last_t + 0.5 / s.camera.fps) break;
    const auto frame =
        static_cast<std::uint32_t>(std::min<double>(frames, std::round(t * s.camera.fps) + 1.0));
    if (frame == previous) continue;
    previous = frame;
    out.push_back({t, frame});
  }
  return out;
}

RadarModel::RadarModel(const Scenario& scenario, const World& world, const SensorRig& rig)
    : scenario_(scenario), world_(world), rig_(rig) {}

void RadarModel::add_point(RadarScan& scan, const Eigen::Vector3d& pw, const Eigen::Vector3d& vw,
                           double power_db, int label, int instance, const EgoState& ego,
                           const Eigen::Isometry3d& w_to_r, Rng& rng) const {
  const RadarConfig& rc = scenario_.radar;
  const Eigen::Vector3d pr = w_to_r * pw;
  const double range_true = pr.norm();
  if (range_true < 0.5) return;
  const double az_true = std::atan2(pr.y(), pr.x());
  const double el_true = std::asin(clamp(pr.z() / range_true, -1.0, 1.0));
  const double range = quantise(range_true + rng.normal(0.0, rc.range_noise_m), rc.range_resolution_m);
  const double az = quantise(az_true / kRad + rng.normal(0.0, rc.angle_noise_deg), rc.angle_resolution_deg);
  const double el = quantise(el_true / kRad + rng.normal(0.0, rc.angle_noise_deg), rc.angle_resolution_deg);
  if (range > rc.max_range_m || range <= 0.0 || std::abs(az) > 0.5 * rc.hfov_deg ||
      std::abs(el) > 0.5 * rc.vfov_deg) {
    return;
  }
  // Line of sight in W; sensor velocity includes the sway rotation about the body origin.
  const Eigen::Matrix3d r_wb = ego.pose.rotation();
  const Eigen::Vector3d sensor_w = w_to_r.inverse() * Eigen::Vector3d::Zero();
  const Eigen::Vector3d los = (pw - sensor_w).normalized();
  const Eigen::Vector3d sensor_velocity =
      ego.velocity_mps + r_wb * ego.angular_velocity_radps.cross(rig_.radar_mount_body());
  const double doppler_true = (vw - sensor_velocity).dot(los);
  const double doppler =
      quantise(doppler_true + rng.normal(0.0, rc.velocity_noise_mps), rc.velocity_resolution_mps);

  RadarPoint p;
  p.range_m = static_cast<float>(range);
  p.azimuth_deg = static_cast<float>(az);
  p.elevation_deg = static_cast<float>(el);
  p.doppler_mps = static_cast<float>(doppler);
  p.power_db = static_cast<float>(power_db);
  const double ce = std::cos(el * kRad);
  const Eigen::Vector3d measured(range * ce * std::cos(az * kRad), range * ce * std::sin(az * kRad),
                                 range * std::sin(el * kRad));
  p.x_m = static_cast<float>(measured.x());
  p.y_m = static_cast<float>(measured.y());
  p.z_m = static_cast<float>(measured.z());
  p.comp_height_m = static_cast<float>((w_to_r.inverse() * measured).z());
  p.comp_velocity_mps = static_cast<float>(doppler + ego.velocity_mps.dot(los));
  p.label = static_cast<std::int16_t>(label);
  p.instance = instance;
  p.flags = static_cast<std::uint16_t>(kPointHasCompHeight | kPointHasCompVelocity | kPointHasLabel |
                                       kPointHasInstance);
  scan.points.push_back(p);
}

RadarScan RadarModel::scan(const RadarScanTime& when, std::int64_t start_ns,
                           const std::vector<double>& occlusion, Rng& rng) const {
  const RadarConfig& rc = scenario_.radar;
  RadarScan scan;
  scan.sequence = scenario_.name;
  scan.frame = when.frame;
  scan.stamp_ns = start_ns + static_cast<std::int64_t>(std::llround(when.t_s * 1e9)) -
                  static_cast<std::int64_t>(std::llround(rc.time_offset_ms * 1e6));
  const double t = when.t_s;
  const EgoState ego = world_.ego_at(t);
  const Eigen::Isometry3d w_to_r = rig_.world_to_radar(ego.pose);
  const Eigen::Isometry3d r_to_w = w_to_r.inverse();
  const Eigen::Vector3d sensor_w = r_to_w * Eigen::Vector3d::Zero();

  const auto& targets = world_.targets();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const Target& target = targets[i];
    const TargetState st = world_.target_at(target, t);
    const BodyPose pose = world_.target_pose(target, t);
    const Eigen::Vector3d centre_r =
        w_to_r * (pose.position_m + Eigen::Vector3d(0, 0, 0.4 * target.height_m));
    const double range = centre_r.norm();
    if (range > rc.max_range_m + 0.5 * target.length_m || range < 1.0) continue;
    const double az = std::atan2(centre_r.y(), centre_r.x()) / kRad;
    if (std::abs(az) > 0.5 * rc.hfov_deg + 5.0) continue;
    const double pd =
        1.0 - (1.0 - rc.min_detection_probability) * std::pow(std::min(1.0, range / rc.max_range_m), 3.0);
    if (!rng.bernoulli(pd)) continue;
    const int cls = static_cast<int>(target.object_class);
    const double range_factor =
        clamp(std::pow(rc.reference_range_m / std::max(range, 1.0), rc.points_range_exponent), 0.3, 1.6);
    const double size_factor =
        clamp(std::pow(target.length_m * target.height_m / kMeanSideArea[cls], 0.3), 0.6, 1.6);
    const double occ = i < occlusion.size() ? occlusion[i] : 0.0;
    const double expected =
        rc.mean_points[static_cast<std::size_t>(cls)] * range_factor * size_factor * (1.0 - 0.4 * occ);
    const int n = rng.poisson(expected);
    if (n <= 0) continue;
    // Faces of the deck outline seen from the radar, weighted by their apparent width.
    const Eigen::Matrix3d r_wt = pose.rotation();
    const Eigen::Vector3d sensor_t = r_wt.transpose() * (sensor_w - pose.position_m);
    const Eigen::Vector2d sensor_xy(sensor_t.x(), sensor_t.y());
    const std::vector<OutlineEdge> edges = deck_outline(target);
    std::vector<double> weights(edges.size(), 0.0);
    double total_weight = 0.0;
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const Eigen::Vector2d to_sensor = (sensor_xy - 0.5 * (edges[e].from + edges[e].to)).normalized();
      weights[e] = edges[e].length * std::max(0.0, edges[e].normal.dot(to_sensor));
      total_weight += weights[e];
    }
    if (total_weight <= 0.0) continue;
    const Eigen::Vector3d velocity_w(st.speed_mps * std::cos(st.heading_rad),
                                     st.speed_mps * std::sin(st.heading_rad), 0.0);
    const double power_mean =
        rc.mean_power_db[static_cast<std::size_t>(cls)] -
        rc.power_range_slope_db * std::log10(std::max(range, 1.0) / rc.reference_range_m);
    const std::size_t first_point = scan.points.size();
    for (int k = 0; k < n; ++k) {
      const double u = rng.uniform();  // height fraction; hulls reflect more than superstructure
      double pick = rng.uniform() * total_weight;
      std::size_t face = edges.size();
      for (std::size_t e = 0; e < edges.size(); ++e) {
        if (weights[e] <= 0.0) continue;
        face = e;
        if (pick < weights[e]) break;
        pick -= weights[e];
      }
      const OutlineEdge& edge = edges[face];
      const Eigen::Vector2d xy = edge.from + (rng.uniform(-0.5, 0.5) + 0.5) * (edge.to - edge.from);
      Eigen::Vector3d pt(xy.x(), xy.y(), 0.0);
      pt.z() = height_at(target, pt.x()) * std::pow(u, 1.6);
      const Eigen::Vector3d pw = pose.position_m + r_wt * pt;
      add_point(scan, pw, velocity_w, power_mean + rng.normal(0.0, rc.power_noise_db), cls, target.id, ego,
                w_to_r, rng);
    }
    // Water multipath: a mirrored copy of part of the object below the surface.
    if (rng.bernoulli(rc.ghost_probability)) {
      const std::size_t produced = scan.points.size() - first_point;
      const std::size_t ghosts = produced / 4;
      for (std::size_t k = 0; k < ghosts; ++k) {
        const RadarPoint& src = scan.points[first_point + k];
        Eigen::Vector3d pw = r_to_w * Eigen::Vector3d(src.x_m, src.y_m, src.z_m);
        pw.z() = -pw.z();
        add_point(scan, pw, velocity_w, src.power_db - 6.0 + rng.normal(0.0, 1.5), -1, -1, ego, w_to_r, rng);
      }
    }
  }

  // Water surface clutter near the boat.
  const Eigen::Matrix3d r_wb = ego.pose.rotation();
  const int water = rng.poisson(rc.water_clutter_per_scan);
  for (int k = 0; k < water; ++k) {
    const double r = rng.uniform(3.0, 35.0);
    const double a = rng.uniform(-0.5, 0.5) * rc.hfov_deg * kRad;
    const Eigen::Vector3d dir_w = r_wb * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    Eigen::Vector3d pw = sensor_w + r * dir_w;
    pw.z() = rng.normal(0.0, 0.1);
    const Eigen::Vector3d wave_velocity(rng.normal(0.0, 0.15), rng.normal(0.0, 0.15), 0.0);
    add_point(scan, pw, wave_velocity, rng.uniform(0.0, 7.0), -1, -1, ego, w_to_r, rng);
  }
  // Banks and walls (static).
  const Waterway& ww = world_.waterway();
  const int bank = rng.poisson(rc.bank_clutter_per_scan);
  for (int k = 0; k < bank; ++k) {
    const bool left = rng.bernoulli(0.5);
    const double y =
        (left ? ww.left_bank_y_m : ww.right_bank_y_m) + (left ? 1.0 : -1.0) * rng.uniform(0.0, 3.0);
    const double x = ego.pose.position_m.x() + rng.uniform(3.0, rc.max_range_m);
    const Eigen::Vector3d pw(x, y, rng.uniform(0.0, ww.bank_height_m + 4.0));
    if ((pw - sensor_w).norm() > rc.max_range_m) continue;
    add_point(scan, pw, Eigen::Vector3d::Zero(), rng.uniform(5.0, 22.0), -1, -1, ego, w_to_r, rng);
  }
  // Bridges: strong static returns from the deck edge and the pillars.
  for (const Bridge& b : world_.bridges()) {
    const double d = b.x_m - ego.pose.position_m.x();
    if (d < 2.0 || d > rc.max_range_m) continue;
    const int n = rng.poisson(40.0 * std::min(1.0, 60.0 / d));
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d pw;
      if (!b.pillar_y_m.empty() && rng.bernoulli(0.5)) {
        const double py = b.pillar_y_m[static_cast<std::size_t>(
            rng.uniform_int(0, static_cast<int>(b.pillar_y_m.size()) - 1))];
        pw = {b.x_m - 0.35 * b.deck_depth_m, py + rng.uniform(-0.5, 0.5) * b.pillar_width_m,
              rng.uniform(0.0, b.deck_bottom_m)};
      } else {
        pw = {b.x_m - 0.5 * b.deck_depth_m, rng.uniform(ww.right_bank_y_m, ww.left_bank_y_m),
              b.deck_bottom_m + rng.uniform(0.0, b.deck_thickness_m)};
      }
      add_point(scan, pw, Eigen::Vector3d::Zero(), rng.uniform(15.0, 28.0), -1, -1, ego, w_to_r, rng);
    }
  }
  rig_.camera().project_points(scan.points);
  return scan;
}

}  // namespace usvt::sim
