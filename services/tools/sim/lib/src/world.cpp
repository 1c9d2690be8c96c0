#include "usvt/sim/world.hpp"

#include <algorithm>
#include <cmath>

namespace usvt::sim {

namespace {

constexpr double kPi = Rng::kPi;
constexpr double kDegToRad = kPi / 180.0;

double clamp(double v, double lo, double hi) {
  return std::min(hi, std::max(lo, v));
}

double wrap_angle(double a) {
  while (a > kPi)
    a -= 2.0 * kPi;
  while (a < -kPi)
    a += 2.0 * kPi;
  return a;
}

// Class sizes (mean, sd) [m]: length, width, total height above water.
struct ClassSize {
  double length, length_sd, width, width_sd, height, height_sd;
};
constexpr ClassSize kSizes[3] = {
    {32.0, 8.0, 7.0, 1.2, 7.5, 1.5},  // ship: inland cargo ship / barge
    {5.5, 1.2, 2.1, 0.3, 1.8, 0.3},   // boat: small open or cabin boat
    {13.0, 3.0, 3.6, 0.5, 4.2, 0.7},  // vessel: patrol or passenger vessel (fast)
};

std::vector<Eigen::Vector3d> box(double x0, double x1, double y0, double y1, double z0, double z1) {
  return {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
          {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
}

// Hull prism with a pointed bow: deck outline at z = deck, slightly smaller water line at z = 0.
std::vector<Eigen::Vector3d> hull(double length, double width, double deck, double bow_fraction) {
  const double hl = 0.5 * length;
  const double hw = 0.5 * width;
  const double shoulder = hl - bow_fraction * length;
  std::vector<Eigen::Vector3d> v;
  for (int level = 0; level < 2; ++level) {
    const double z = level == 0 ? 0.0 : deck;
    const double s = level == 0 ? 0.9 : 1.0;  // water line narrower
    v.emplace_back(-hl * s, -hw * s, z);
    v.emplace_back(-hl * s, hw * s, z);
    v.emplace_back(shoulder * s, hw * s, z);
    v.emplace_back(hl * (level == 0 ? 0.92 : 1.0), 0.0, z);
    v.emplace_back(shoulder * s, -hw * s, z);
  }
  return v;
}

std::array<double, 3> pick_color(Rng& rng, const std::vector<std::array<double, 3>>& palette) {
  return palette[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(palette.size()) - 1))];
}

void build_shape(Target& t, Rng& rng) {
  const double L = t.length_m, W = t.width_m, H = t.height_m;
  const double hl = 0.5 * L, hw = 0.5 * W;
  const std::array<double, 3> white{225, 228, 230};
  const std::array<double, 3> red_light{40, 40, 255}, green_light{60, 255, 60}, white_light{230, 245, 255},
      window_light{90, 210, 255};
  switch (t.object_class) {
    case ObjectClass::kShip: {
      const double deck = 0.35 * H;
      t.parts.push_back({hull(L, W, deck, 0.12),
                         pick_color(rng, {{40, 40, 120}, {35, 35, 35}, {90, 60, 30}, {30, 70, 40}})});
      // Cargo hold / containers amidships, wheelhouse at the stern.
      t.parts.push_back({box(-0.25 * L, 0.3 * L, -0.45 * W, 0.45 * W, deck, deck + 0.22 * H),
                         pick_color(rng, {{40, 90, 170}, {60, 60, 160}, {150, 110, 60}, {70, 120, 70}})});
      t.parts.push_back({box(-hl, -hl + 0.18 * L, -0.4 * W, 0.4 * W, deck, 0.9 * H), white});
      t.parts.push_back({box(-hl + 0.05 * L, -hl + 0.08 * L, -0.05 * W, 0.05 * W, 0.9 * H, H), {60, 60, 60}});
      t.lights.push_back({{-hl + 0.065 * L, 0.0, H}, white_light});
      t.lights.push_back({{-hl + 0.1 * L, 0.4 * W, 0.8 * H}, red_light});
      t.lights.push_back({{-hl + 0.1 * L, -0.4 * W, 0.8 * H}, green_light});
      t.lights.push_back({{-hl + 0.05 * L, 0.0, 0.7 * H}, window_light});
      break;
    }
    case ObjectClass::kBoat: {
      const double deck = 0.5 * H;
      t.parts.push_back({hull(L, W, deck, 0.3),
                         pick_color(rng, {{230, 230, 230}, {40, 120, 230}, {60, 140, 60}, {150, 80, 40}})});
      t.parts.push_back({box(-0.2 * L, 0.1 * L, -0.3 * W, 0.3 * W, deck, H),
                         pick_color(rng, {{200, 200, 200}, {70, 70, 70}, {40, 60, 160}})});
      t.lights.push_back({{0.0, 0.0, H}, white_light});
      t.lights.push_back({{0.3 * L, 0.3 * W, deck}, red_light});
      t.lights.push_back({{0.3 * L, -0.3 * W, deck}, green_light});
      break;
    }
    default: {  // vessel
      const double deck = 0.4 * H;
      t.parts.push_back(
          {hull(L, W, deck, 0.25), pick_color(rng, {{170, 170, 170}, {220, 220, 220}, {120, 100, 70}})});
      // Cabin narrowing to the roof.
      std::vector<Eigen::Vector3d> cabin = {{-0.3 * L, -0.42 * W, deck},    {0.15 * L, -0.42 * W, deck},
                                            {0.15 * L, 0.42 * W, deck},     {-0.3 * L, 0.42 * W, deck},
                                            {-0.3 * L, -0.32 * W, 0.8 * H}, {0.02 * L, -0.32 * W, 0.8 * H},
                                            {0.02 * L, 0.32 * W, 0.8 * H},  {-0.3 * L, 0.32 * W, 0.8 * H}};
      t.parts.push_back({cabin, pick_color(rng, {{235, 235, 235}, {60, 60, 60}, {150, 60, 40}})});
      t.parts.push_back({box(-0.15 * L, -0.12 * L, -0.04 * W, 0.04 * W, 0.8 * H, H), {50, 50, 50}});
      t.lights.push_back({{-0.135 * L, 0.0, H}, white_light});
      t.lights.push_back({{0.1 * L, hw * 0.9, deck}, red_light});
      t.lights.push_back({{0.1 * L, -hw * 0.9, deck}, green_light});
      t.lights.push_back({{0.0, 0.0, 0.65 * H}, window_light});
      break;
    }
  }
}

// Triangular range distribution with its mode at 90 m (the paper's most populated range bin is 80-100 m).
double draw_range(Rng& rng, double lo, double hi) {
  const double mode = clamp(90.0, lo, hi);
  const double u = rng.uniform();
  const double f = (mode - lo) / (hi - lo);
  if (u < f) return lo + std::sqrt(u * (hi - lo) * (mode - lo));
  return hi - std::sqrt((1.0 - u) * (hi - lo) * (hi - mode));
}

enum class Behaviour { kCrossing, kOncoming, kSameDirection, kOvertaking, kTurning, kMoored };

}  // namespace

Eigen::Matrix3d BodyPose::rotation() const {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::array<Eigen::Vector3d, 8> Target::box_corners() const {
  const double hl = 0.5 * length_m, hw = 0.5 * width_m;
  return {Eigen::Vector3d(-hl, -hw, 0),        Eigen::Vector3d(hl, -hw, 0),
          Eigen::Vector3d(hl, hw, 0),          Eigen::Vector3d(-hl, hw, 0),
          Eigen::Vector3d(-hl, -hw, height_m), Eigen::Vector3d(hl, -hw, height_m),
          Eigen::Vector3d(hl, hw, height_m),   Eigen::Vector3d(-hl, hw, height_m)};
}

double default_width_m(WaterwayType type) {
  switch (type) {
    case WaterwayType::kWideRiver:
      return 160.0;
    case WaterwayType::kNarrowRiver:
      return 45.0;
    case WaterwayType::kLake:
      return 700.0;
    case WaterwayType::kCanal:
      return 28.0;
    case WaterwayType::kMoat:
      return 36.0;
    case WaterwayType::kDock:
      return 120.0;
  }
  return 100.0;
}

double default_bank_height_m(WaterwayType type) {
  switch (type) {
    case WaterwayType::kWideRiver:
      return 2.5;
    case WaterwayType::kNarrowRiver:
      return 1.8;
    case WaterwayType::kLake:
      return 3.0;
    case WaterwayType::kCanal:
      return 1.6;
    case WaterwayType::kMoat:
      return 5.0;
    case WaterwayType::kDock:
      return 2.2;
  }
  return 2.0;
}

World World::build(const Scenario& s, Rng& rng) {
  World world;
  world.duration_s_ = static_cast<double>(s.frame_count()) / s.camera.fps;
  world.ego_ = s.ego;

  Waterway& ww = world.waterway_;
  ww.type = s.world.waterway;
  const double width = s.world.width_m > 0.0 ? s.world.width_m : default_width_m(ww.type);
  ww.bank_height_m = s.world.bank_height_m > 0.0 ? s.world.bank_height_m : default_bank_height_m(ww.type);
  ww.vertical_walls =
      ww.type == WaterwayType::kCanal || ww.type == WaterwayType::kMoat || ww.type == WaterwayType::kDock;
  // The ego starts near the centre line (W origin); the banks are placed around it.
  const double centre_offset = -s.ego.lateral_offset_m;
  ww.left_bank_y_m = 0.5 * width + centre_offset;
  ww.right_bank_y_m = -0.5 * width + centre_offset;

  world.phase_roll_ = rng.uniform(0.0, 2.0 * kPi);
  world.phase_pitch_ = rng.uniform(0.0, 2.0 * kPi);
  world.phase_heave_ = rng.uniform(0.0, 2.0 * kPi);
  world.phase_yaw_ = rng.uniform(0.0, 2.0 * kPi);
  world.phase_lateral_ = rng.uniform(0.0, 2.0 * kPi);
  if (s.ego.jolts_per_minute > 0.0) {
    Rng jolt_rng(mix_seed(s.seed, 0x6a6f6c74));  // "jolt"
    const double mean_gap_s = 60.0 / s.ego.jolts_per_minute;
    for (double t = jolt_rng.uniform(0.0, mean_gap_s); t < world.duration_s_;
         t += mean_gap_s * jolt_rng.uniform(0.4, 1.6)) {
      Jolt j;
      j.t_s = t;
      const double a = s.ego.jolt_amplitude_deg * kDegToRad * jolt_rng.uniform(0.6, 1.2);
      j.pitch_rad = jolt_rng.uniform() < 0.5 ? -a : a;
      j.roll_rad = 0.5 * (jolt_rng.uniform() < 0.5 ? -a : a);
      world.jolts_.push_back(j);
    }
  }

  for (double d : s.world.bridge_distances_m) {
    Bridge b;
    b.x_m = d;
    b.deck_bottom_m = s.world.bridge_deck_height_m;
    b.deck_thickness_m = 1.0 + 0.1 * s.world.bridge_deck_height_m;
    b.deck_depth_m = rng.uniform(6.0, 10.0);
    b.pillar_width_m = std::max(1.2, 0.03 * width);
    const int spans = s.world.bridge_spans;
    for (int i = 1; i < spans; ++i) {
      b.pillar_y_m.push_back(ww.right_bank_y_m + width * static_cast<double>(i) / static_cast<double>(spans));
    }
    world.bridges_.push_back(b);
  }

  // Targets.
  const double margin = 3.0;
  const double y_lo = ww.right_bank_y_m + margin;
  const double y_hi = ww.left_bank_y_m - margin;
  const int counts[3] = {s.targets.ships, s.targets.boats, s.targets.vessels};
  int next_id = 1;
  const auto make_target = [&](ObjectClass cls, Rng& draw) {
    const auto& size = kSizes[static_cast<int>(cls)];
    Target t;
    t.id = next_id++;
    t.object_class = cls;
    t.length_m = clamp(draw.normal(size.length, size.length_sd), 0.5 * size.length, 1.6 * size.length);
    t.width_m = clamp(draw.normal(size.width, size.width_sd), 0.6 * size.width, 1.5 * size.width);
    t.height_m = clamp(draw.normal(size.height, size.height_sd), 0.6 * size.height, 1.5 * size.height);
    // A canal cannot hold a 40 m ship across it: cap the length by the width.
    t.length_m = std::min(t.length_m, 0.8 * (y_hi - y_lo) + 4.0 * t.width_m);
    t.lit = s.world.time_of_day == TimeOfDay::kDay || draw.bernoulli(s.targets.lit_fraction_at_night);
    build_shape(t, draw);
    return t;
  };

  for (int cls = 0; cls < 3; ++cls) {
    for (int k = 0; k < counts[cls]; ++k) {
      const auto object_class = static_cast<ObjectClass>(cls);
      Target t = make_target(object_class, rng);
      const double mean_speed = s.targets.mean_speed_mps[static_cast<std::size_t>(cls)];
      double speed = clamp(rng.normal(mean_speed, 0.3 * mean_speed), 0.15 * mean_speed, 2.0 * mean_speed);
      // Behaviour mix: vessels often overtake; everyone may cross, meet, follow or turn.
      Behaviour behaviour;
      const double u = rng.uniform();
      if (object_class == ObjectClass::kVessel && u < 0.4) {
        behaviour = Behaviour::kOvertaking;
      } else if (u < 0.3) {
        behaviour = Behaviour::kCrossing;
      } else if (u < 0.55) {
        behaviour = Behaviour::kOncoming;
      } else if (u < 0.8) {
        behaviour = Behaviour::kSameDirection;
      } else {
        behaviour = Behaviour::kTurning;
      }
      const double range = draw_range(rng, s.targets.min_range_m, s.targets.max_range_m);
      const double bearing = rng.uniform(-45.0, 45.0) * kDegToRad;
      TargetState st;
      st.x_m = range * std::cos(bearing);
      st.y_m = clamp(range * std::sin(bearing), y_lo + 0.5 * t.width_m, y_hi - 0.5 * t.width_m);
      double turn_rate = 0.0, turn_start = 0.0, turn_end = 0.0;
      switch (behaviour) {
        case Behaviour::kCrossing: {
          const double side = st.y_m > 0.5 * (y_lo + y_hi) ? -1.0 : 1.0;  // head to the far bank
          st.heading_rad = side * rng.uniform(55.0, 125.0) * kDegToRad;
          break;
        }
        case Behaviour::kOncoming:
          st.heading_rad = kPi + rng.normal(0.0, 5.0) * kDegToRad;
          break;
        case Behaviour::kSameDirection:
          st.heading_rad = rng.normal(0.0, 5.0) * kDegToRad;
          break;
        case Behaviour::kOvertaking: {
          // Starts beside or behind the ego, out of view, and passes it.
          st.x_m = rng.uniform(-40.0, 0.0);
          const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
          st.y_m = clamp(side * rng.uniform(8.0, 30.0), y_lo + t.width_m, y_hi - t.width_m);
          st.heading_rad = rng.normal(0.0, 3.0) * kDegToRad;
          speed = std::max(speed, s.ego.speed_mps + rng.uniform(1.0, 2.5));
          break;
        }
        case Behaviour::kTurning:
          st.heading_rad = rng.uniform(-kPi, kPi);
          turn_rate = (rng.bernoulli(0.5) ? 1.0 : -1.0) * rng.uniform(2.0, 6.0) * kDegToRad;
          turn_start = rng.uniform(0.0, 0.5 * world.duration_s_);
          turn_end = turn_start + rng.uniform(8.0, 25.0);
          break;
        case Behaviour::kMoored:
          break;
      }
      st.speed_mps = speed;
      // Integrate; near a bank a target turns back towards the waterway axis.
      const auto steps = static_cast<std::size_t>(std::ceil(world.duration_s_ / kStepS)) + 2;
      t.track.reserve(steps);
      for (std::size_t i = 0; i < steps; ++i) {
        t.track.push_back(st);
        const double time = static_cast<double>(i) * kStepS;
        double rate = (time >= turn_start && time < turn_end) ? turn_rate : 0.0;
        const double lateral_velocity = std::sin(st.heading_rad);
        const double clearance = 2.0 * t.width_m + 0.3 * t.length_m;
        if ((st.y_m > y_hi - clearance && lateral_velocity > 0.0) ||
            (st.y_m < y_lo + clearance && lateral_velocity < 0.0)) {
          // Turn towards the nearer of the two axis directions.
          const double target_heading = std::cos(st.heading_rad) >= 0.0 ? 0.0 : kPi;
          const double err = wrap_angle(target_heading - st.heading_rad);
          rate = (err > 0.0 ? 1.0 : -1.0) * 8.0 * kDegToRad;
        }
        st.heading_rad = wrap_angle(st.heading_rad + rate * kStepS);
        st.x_m += st.speed_mps * std::cos(st.heading_rad) * kStepS;
        st.y_m = clamp(st.y_m + st.speed_mps * std::sin(st.heading_rad) * kStepS, y_lo, y_hi);
      }
      world.targets_.push_back(std::move(t));
    }
  }
  // Moored boats along the banks (speed 0), mostly in docks.
  for (int k = 0; k < s.targets.moored; ++k) {
    Target t = make_target(k % 3 == 2 ? ObjectClass::kShip : ObjectClass::kBoat, rng);
    TargetState st;
    st.x_m = rng.uniform(25.0, std::min(180.0, s.targets.max_range_m));
    const bool left = rng.bernoulli(0.5);
    st.y_m = left ? ww.left_bank_y_m - 0.6 * t.width_m - 0.5 : ww.right_bank_y_m + 0.6 * t.width_m + 0.5;
    st.heading_rad = rng.bernoulli(0.5) ? 0.0 : kPi;
    st.speed_mps = 0.0;
    const auto steps = static_cast<std::size_t>(std::ceil(world.duration_s_ / kStepS)) + 2;
    t.track.assign(steps, st);
    world.targets_.push_back(std::move(t));
  }
  if (s.targets.encounters > 0) {
    // Their own stream: scenarios without encounters draw exactly as before.
    Rng encounter_rng(mix_seed(s.seed, 0x656e63));  // "enc"
    const Target look = make_target(ObjectClass::kBoat, encounter_rng);
    --next_id;  // the look is a template, not a target
    world.add_encounters(s, look, y_lo, y_hi, next_id, encounter_rng);
  }
  return world;
}

void World::add_encounters(const Scenario& s, const Target& look, double y_lo, double y_hi, int& next_id,
                           Rng& rng) {
  const int n = s.targets.encounters;
  const auto steps = static_cast<std::size_t>(std::ceil(duration_s_ / kStepS)) + 2;
  const double mean_speed = s.targets.mean_speed_mps[static_cast<std::size_t>(ObjectClass::kBoat)];
  for (int k = 0; k < n; ++k) {
    // The meeting time: one slot of the sequence each, away from its ends.
    const double slot = duration_s_ / n;
    const double t_meet = slot * (k + rng.uniform(0.3, 0.7));
    const EgoState ego = ego_at(t_meet);
    const double near_range = rng.uniform(s.targets.encounter_near_m[0], s.targets.encounter_near_m[1]);
    const double ranges[2] = {
        near_range, near_range + rng.uniform(s.targets.encounter_gap_m[0], s.targets.encounter_gap_m[1])};
    // Within +-20 degrees of the bow, and with both meeting points on the water.
    const double far = ranges[1];
    const double lo =
        std::max(-std::sin(20.0 * kDegToRad), (y_lo + look.width_m - ego.pose.position_m.y()) / far);
    const double hi =
        std::min(std::sin(20.0 * kDegToRad), (y_hi - look.width_m - ego.pose.position_m.y()) / far);
    const double bearing = ego.pose.yaw_rad + std::asin(lo < hi ? rng.uniform(lo, hi) : 0.5 * (lo + hi));
    const double near_side = rng.bernoulli(0.5) ? 1.0 : -1.0;  // the near boat heads left (+y) or right
    for (int twin = 0; twin < 2; ++twin) {
      Target t = look;  // the same size, shape and paint: only the range tells them apart
      t.id = next_id++;
      const double side = twin == 0 ? near_side : -near_side;
      const double heading = side * (90.0 + rng.uniform(-15.0, 15.0)) * kDegToRad;
      const double speed =
          clamp(rng.normal(mean_speed, 0.25 * mean_speed), 0.6 * mean_speed, 1.6 * mean_speed);
      const double meet_x = ego.pose.position_m.x() + ranges[twin] * std::cos(bearing);
      const double meet_y = ego.pose.position_m.y() + ranges[twin] * std::sin(bearing);
      // On the water between the banks; before and after, it waits still at the bank (a mooring there).
      const double vy = speed * std::sin(heading);
      const double dt_a = (y_lo + 0.5 * t.width_m - meet_y) / vy,
                   dt_b = (y_hi - 0.5 * t.width_m - meet_y) / vy;
      const double dt_min = std::min(dt_a, dt_b), dt_max = std::max(dt_a, dt_b);
      t.track.reserve(steps);
      for (std::size_t i = 0; i < steps; ++i) {
        const double dt_free = static_cast<double>(i) * kStepS - t_meet;
        const double dt = clamp(dt_free, dt_min, dt_max);
        TargetState st;
        st.heading_rad = heading;
        st.speed_mps = dt == dt_free ? speed : 0.0;
        st.x_m = meet_x + speed * std::cos(heading) * dt;
        st.y_m = meet_y + vy * dt;
        t.track.push_back(st);
      }
      targets_.push_back(std::move(t));
    }
  }
}

EgoState World::ego_at(double t) const {
  const double w = 2.0 * kPi / ego_.sway_period_s;
  const double ar = ego_.roll_amplitude_deg * kDegToRad;
  const double ap = ego_.pitch_amplitude_deg * kDegToRad;
  const double wp = 1.13 * w;
  const double wl = 2.0 * kPi / 40.0;  // slow lateral wander
  const double wy = 2.0 * kPi / 17.0;
  const double lateral_amp = 1.5;
  const double ay = ego_.yaw_wander_deg * kDegToRad;
  const double v = std::max(ego_.speed_mps, 1e-3);

  EgoState e;
  const double y = lateral_amp * std::sin(wl * t + phase_lateral_);
  const double dy = lateral_amp * wl * std::cos(wl * t + phase_lateral_);
  e.pose.position_m = {ego_.speed_mps * t, y, ego_.heave_amplitude_m * std::sin(w * t + phase_heave_)};
  e.velocity_mps = {ego_.speed_mps, dy, ego_.heave_amplitude_m * w * std::cos(w * t + phase_heave_)};
  const double course = std::atan2(dy, v);
  e.pose.yaw_rad = course + ay * std::sin(wy * t + phase_yaw_);
  e.pose.roll_rad = ar * (std::sin(w * t + phase_roll_) + 0.35 * std::sin(2.31 * w * t + 2.0 * phase_roll_));
  e.pose.pitch_rad =
      ap * (std::sin(wp * t + phase_pitch_) + 0.3 * std::sin(1.73 * wp * t + 3.0 * phase_pitch_));
  const double droll =
      ar * (w * std::cos(w * t + phase_roll_) + 0.35 * 2.31 * w * std::cos(2.31 * w * t + 2.0 * phase_roll_));
  const double dpitch = ap * (wp * std::cos(wp * t + phase_pitch_) +
                              0.3 * 1.73 * wp * std::cos(1.73 * wp * t + 3.0 * phase_pitch_));
  // d(course)/dt of atan2(dy, v) with d2y = -lateral_amp wl^2 sin(.).
  const double d2y = -lateral_amp * wl * wl * std::sin(wl * t + phase_lateral_);
  const double dcourse = v * d2y / (v * v + dy * dy);
  const double dyaw = dcourse + ay * wy * std::cos(wy * t + phase_yaw_);
  // Wave slams: a * g(tau), g = (tau / rise) exp(1 - tau / rise), peak 1 at tau = rise.
  constexpr double kRiseS = 0.1;
  double jolt_roll = 0.0, jolt_pitch = 0.0, jolt_droll = 0.0, jolt_dpitch = 0.0;
  for (const Jolt& j : jolts_) {
    const double tau = t - j.t_s;
    if (tau < 0.0 || tau > 30.0 * kRiseS) continue;
    const double x = tau / kRiseS;
    const double g = x * std::exp(1.0 - x);
    const double dg = std::exp(1.0 - x) * (1.0 - x) / kRiseS;
    jolt_pitch += j.pitch_rad * g;
    jolt_roll += j.roll_rad * g;
    jolt_dpitch += j.pitch_rad * dg;
    jolt_droll += j.roll_rad * dg;
  }
  e.pose.roll_rad += jolt_roll;
  e.pose.pitch_rad += jolt_pitch;
  e.angular_velocity_radps = {droll + jolt_droll, -(dpitch + jolt_dpitch), dyaw};  // small-angle body rates
  return e;
}

TargetState World::target_at(const Target& target, double t) const {
  if (target.track.empty()) return {};
  const double pos = std::max(0.0, t / kStepS);
  const auto i = std::min(static_cast<std::size_t>(pos), target.track.size() - 1);
  const std::size_t j = std::min(i + 1, target.track.size() - 1);
  const double f = std::min(1.0, pos - static_cast<double>(i));
  const TargetState& a = target.track[i];
  const TargetState& b = target.track[j];
  TargetState out;
  out.x_m = a.x_m + f * (b.x_m - a.x_m);
  out.y_m = a.y_m + f * (b.y_m - a.y_m);
  out.heading_rad = wrap_angle(a.heading_rad + f * wrap_angle(b.heading_rad - a.heading_rad));
  out.speed_mps = a.speed_mps + f * (b.speed_mps - a.speed_mps);
  return out;
}

BodyPose World::target_pose(const Target& target, double t) const {
  const TargetState st = target_at(target, t);
  BodyPose pose;
  pose.position_m = {st.x_m, st.y_m, 0.0};
  pose.yaw_rad = st.heading_rad;
  return pose;
}

}  // namespace usvt::sim
