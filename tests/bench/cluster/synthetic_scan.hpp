#pragma once
// Labelled synthetic radar scans for the clustering benchmark and the quality sweep: extended targets (hull
// outlines with returns spread along their length) on water clutter, in the radar frame (x forward, y left).

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "usvt/types/sensor.hpp"

namespace usvt::cluster::bench {

struct SyntheticTarget {
  double x_m, y_m, heading_rad, length_m, width_m, speed_mps;
  int label;  // 0 ship, 1 boat, 2 vessel
};

inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11U) / 9007199254740992.0;
}

// `targets` objects with about points_per_target returns each, plus clutter_points uniform over the field of
// view.
inline std::vector<RadarPoint> synthetic_scan(std::uint64_t seed, int targets, int points_per_target,
                                              int clutter_points, double max_range_m = 200.0) {
  std::mt19937_64 rng(seed);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * uniform01(rng); };
  auto gauss = [&]() {
    return (uniform01(rng) + uniform01(rng) + uniform01(rng) + uniform01(rng) - 2.0) * 1.7;
  };
  std::vector<RadarPoint> points;
  points.reserve(static_cast<std::size_t>(targets * points_per_target + clutter_points));
  auto push = [&](double x, double y, double z, double power, double radial, int label, int instance) {
    RadarPoint p;
    p.x_m = static_cast<float>(x);
    p.y_m = static_cast<float>(y);
    p.z_m = static_cast<float>(z);
    p.range_m = static_cast<float>(std::sqrt(x * x + y * y + z * z));
    p.azimuth_deg = static_cast<float>(std::atan2(y, x) * 57.29577951308232);
    p.power_db = static_cast<float>(power);
    p.doppler_mps = static_cast<float>(radial);
    p.comp_velocity_mps = static_cast<float>(radial);
    p.label = static_cast<std::int16_t>(label);
    p.instance = instance;
    p.flags = kPointHasCompVelocity | (label >= 0 ? kPointHasLabel | kPointHasInstance : 0);
    points.push_back(p);
  };
  std::vector<SyntheticTarget> placed;
  for (int t = 0; t < targets; ++t) {
    SyntheticTarget tg{};
    tg.label = static_cast<int>(rng() % 3);
    tg.length_m = tg.label == 1 ? u(3.0, 8.0) : (tg.label == 0 ? u(15.0, 40.0) : u(8.0, 20.0));
    tg.width_m = tg.length_m * u(0.25, 0.4);
    tg.speed_mps = tg.label == 2 ? u(1.5, 4.0) : u(0.0, 1.5);
    // keep targets apart so the ground truth is unambiguous
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double r = u(10.0, max_range_m), az = u(-0.9, 0.9);
      tg.x_m = r * std::cos(az);
      tg.y_m = r * std::sin(az);
      bool clear = true;
      for (const SyntheticTarget& o : placed) {
        if (std::hypot(o.x_m - tg.x_m, o.y_m - tg.y_m) < 0.6 * (o.length_m + tg.length_m) + 6.0)
          clear = false;
      }
      if (clear) break;
    }
    tg.heading_rad = u(-3.14159, 3.14159);
    placed.push_back(tg);
    const double vx = tg.speed_mps * std::cos(tg.heading_rad), vy = tg.speed_mps * std::sin(tg.heading_rad);
    const double c = std::cos(tg.heading_rad), s = std::sin(tg.heading_rad);
    const int count =
        std::max(3, static_cast<int>(points_per_target * u(0.5, 1.5) * (tg.label == 1 ? 0.5 : 1.0)));
    const double base_power = tg.label == 1 ? 11.6 : (tg.label == 0 ? 14.6 : 14.0);
    for (int k = 0; k < count; ++k) {
      const double along = u(-0.5, 0.5) * tg.length_m, across = u(-0.5, 0.5) * tg.width_m;
      const double x = tg.x_m + along * c - across * s + 0.15 * gauss();
      const double y = tg.y_m + along * s + across * c + 0.15 * gauss();
      const double az = std::atan2(y, x);
      const double radial = std::cos(az) * vx + std::sin(az) * vy + 0.1 * gauss();
      push(x, y, u(0.0, 4.0), base_power + 2.0 * gauss(), radial, tg.label, t);
    }
  }
  for (int k = 0; k < clutter_points; ++k) {
    const double r = u(2.0, max_range_m), az = u(-0.95, 0.95);
    push(r * std::cos(az), r * std::sin(az), u(-0.5, 0.5), u(0.0, 9.0), 0.2 * gauss(), -1, -1);
  }
  return points;
}

}  // namespace usvt::cluster::bench
