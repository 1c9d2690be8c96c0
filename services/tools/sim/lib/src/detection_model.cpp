#include <algorithm>
#include <cmath>

#include "usvt/sim/sensors.hpp"

namespace usvt::sim {

namespace {

double clamp01(double v) {
  return std::min(1.0, std::max(0.0, v));
}
double smoothstep(double lo, double hi, double v) {
  const double t = clamp01((v - lo) / (hi - lo));
  return t * t * (3.0 - 2.0 * t);
}

// The fraction of the box the droplet's disk covers, on a 8 x 8 grid of sample points.
double covered_fraction(const BoxTlwh& box, const Droplet& d) {
  constexpr int kGrid = 8;
  int inside = 0;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const double u = box.left + (i + 0.5) / kGrid * box.width;
      const double v = box.top + (j + 0.5) / kGrid * box.height;
      if (std::hypot(u - d.u_px, v - d.v_px) < d.radius_px) ++inside;
    }
  }
  return static_cast<double>(inside) / (kGrid * kGrid);
}

}  // namespace

std::vector<dataset::DetRow> simulate_detections(const Scenario& s, const FrameView& view,
                                                 const std::vector<Droplet>& droplets, Rng& rng) {
  const DetectionModelConfig& dm = s.detections;
  std::vector<dataset::DetRow> rows;
  const double w = s.camera.width_px, h = s.camera.height_px;
  const double scale = h / 1080.0;  // detector sees a 640-px letterbox: size terms are relative to 1080p
  const TimeOfDay time = s.world.time_of_day;
  const Weather weather = s.world.weather;
  const double weather_factor = weather == Weather::kRain ? 0.9 : weather == Weather::kSnow ? 0.9 : 1.0;
  for (const TargetView& tv : view.targets) {
    if (!tv.annotated) continue;
    const double box_h = tv.box.height / scale;
    const double size_term = smoothstep(6.0, 40.0, box_h);
    const double vis_term = smoothstep(0.1, 0.6, tv.visibility);
    double light_term = 1.0;
    if (time == TimeOfDay::kNight) light_term = tv.lit ? 0.75 : 0.35;
    if (time == TimeOfDay::kNightfall) light_term = tv.lit ? 0.9 : 0.6;
    const double fog_term =
        weather == Weather::kFog ? std::exp(-tv.distance_m / (1.5 * s.world.fog_visibility_m)) : 1.0;
    double droplet_term = 1.0;
    for (const Droplet& d : droplets) {
      if (view.frame < d.first_frame || view.frame > d.last_frame) continue;
      if (dm.droplet_occlusion > 0.0) {
        droplet_term *= 1.0 - dm.droplet_occlusion * covered_fraction(tv.box, d);
        continue;
      }
      const double cx = std::max(tv.box.left, std::min(d.u_px, tv.box.right()));
      const double cy = std::max(tv.box.top, std::min(d.v_px, tv.box.bottom()));
      if (std::hypot(cx - d.u_px, cy - d.v_px) < d.radius_px) droplet_term = std::min(droplet_term, 0.45);
    }
    const double quality = size_term * vis_term * light_term * fog_term * droplet_term * weather_factor;
    const double p_detect = (1.0 - dm.miss_probability) * std::min(1.0, 0.08 + 1.1 * quality);
    if (!rng.bernoulli(p_detect)) continue;
    const double conf = 0.12 + 0.83 * quality + rng.normal(0.0, dm.confidence_noise);
    if (conf < dm.min_confidence) continue;
    const double jitter = dm.jitter_fraction * (1.0 + 2.5 * (1.0 - quality));
    const double bw = tv.box.width * (1.0 + rng.normal(0.0, jitter));
    const double bh = tv.box.height * (1.0 + rng.normal(0.0, jitter));
    const double bx = tv.box.center_x() + rng.normal(0.0, jitter) * tv.box.width;
    const double by = tv.box.center_y() + rng.normal(0.0, jitter) * tv.box.height;
    dataset::DetRow row;
    row.frame = view.frame;
    const double left = std::max(0.0, bx - 0.5 * bw), top = std::max(0.0, by - 0.5 * bh);
    row.box = {left, top, std::min(w, bx + 0.5 * bw) - left, std::min(h, by + 0.5 * bh) - top};
    if (row.box.width < 1.0 || row.box.height < 1.0) continue;
    row.confidence = std::min(0.99, conf);
    row.class_id = static_cast<int>(tv.object_class);
    rows.push_back(row);
  }
  // False positives: wave crests, buoys, bank clutter near the horizon; more in rain, glare and at night.
  double fp_rate = dm.false_positives_per_frame;
  if (s.world.glare) fp_rate *= 2.5;
  if (weather == Weather::kRain || weather == Weather::kSnow) fp_rate *= 1.8;
  if (time == TimeOfDay::kNight) fp_rate *= 2.0;
  const int fps = rng.poisson(fp_rate);
  const double horizon = 0.5 * h;
  for (int k = 0; k < fps; ++k) {
    dataset::DetRow row;
    row.frame = view.frame;
    const double bw = rng.uniform(12.0, 80.0) * scale;
    const double bh = bw * rng.uniform(0.35, 0.8);
    const double cx = rng.uniform(0.05, 0.95) * w;
    const double cy = horizon + rng.normal(0.0, 0.04 * h) + 0.3 * bh;
    const double left = std::max(0.0, cx - 0.5 * bw), top = std::max(0.0, cy - 0.5 * bh);
    row.box = {left, top, std::min(w, cx + 0.5 * bw) - left, std::min(h, cy + 0.5 * bh) - top};
    if (row.box.width < 1.0 || row.box.height < 1.0) continue;
    row.confidence = std::min(0.75, 0.1 + 0.5 * std::pow(rng.uniform(), 2.0));
    row.class_id = static_cast<int>(ObjectClass::kBoat);  // clutter is mostly taken for small boats
    rows.push_back(row);
  }
  return rows;
}

}  // namespace usvt::sim
