#include "usvt/bench/conditions.hpp"

#include <algorithm>
#include <filesystem>

namespace usvt::bench {

const char* to_string(ConditionGroup group) {
  switch (group) {
    case ConditionGroup::kClear:
      return "clear";
    case ConditionGroup::kNight:
      return "night";
    case ConditionGroup::kWeather:
      return "fog/rain/snow";
    case ConditionGroup::kDroplets:
      return "droplets";
    case ConditionGroup::kBridge:
      return "bridge";
    case ConditionGroup::kSway:
      return "sway";
    case ConditionGroup::kCrossings:
      return "crossings";
    case ConditionGroup::kRadarFaults:
      return "radar faults";
    case ConditionGroup::kEncounters:
      return "encounters";
  }
  return "?";
}

std::vector<ConditionGroup> all_condition_groups() {
  return {ConditionGroup::kClear,     ConditionGroup::kNight,       ConditionGroup::kWeather,
          ConditionGroup::kDroplets,  ConditionGroup::kBridge,      ConditionGroup::kSway,
          ConditionGroup::kCrossings, ConditionGroup::kRadarFaults, ConditionGroup::kEncounters};
}

std::vector<ConditionGroup> condition_groups(const sim::Scenario& scenario, const ConditionConfig& config) {
  std::vector<ConditionGroup> groups;
  const auto& world = scenario.world;
  if (world.time_of_day != sim::TimeOfDay::kDay) groups.push_back(ConditionGroup::kNight);
  if (world.weather == sim::Weather::kFog || world.weather == sim::Weather::kRain ||
      world.weather == sim::Weather::kSnow) {
    groups.push_back(ConditionGroup::kWeather);
  }
  if (world.lens_droplets > 0) groups.push_back(ConditionGroup::kDroplets);
  const double duration_s = scenario.frames > 0 ? scenario.frames / scenario.camera.fps : scenario.duration_s;
  const double travel_m = std::max(0.0, scenario.ego.speed_mps) * duration_s;
  for (const double bridge_m : world.bridge_distances_m) {
    // Closest approach along the waterway: 0 if the ego passes under the bridge.
    const double closest_m = bridge_m < 0.0 ? -bridge_m : std::max(0.0, bridge_m - travel_m);
    if (closest_m <= config.bridge_near_m) {
      groups.push_back(ConditionGroup::kBridge);
      break;
    }
  }
  if (scenario.ego.jolts_per_minute > 0.0 || scenario.ego.roll_amplitude_deg >= config.sway_roll_deg)
    groups.push_back(ConditionGroup::kSway);
  const auto& t = scenario.targets;
  if (t.ships + t.boats + t.vessels >= config.crossings_min_targets)
    groups.push_back(ConditionGroup::kCrossings);
  if (t.encounters > 0) groups.push_back(ConditionGroup::kEncounters);
  const auto& r = scenario.radar;
  const auto nonzero = [](const std::array<double, 3>& v) {
    return v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0;
  };
  if (nonzero(r.calibration_error_deg) || nonzero(r.calibration_error_m))
    groups.push_back(ConditionGroup::kRadarFaults);
  if (groups.empty()) groups.push_back(ConditionGroup::kClear);
  return groups;
}

std::string scenario_path(const dataset::SequencePaths& paths) {
  return paths.sequence_dir + "/usvt-sim.yaml";
}

Expected<sim::Scenario> load_sequence_scenario(const dataset::SequencePaths& paths) {
  const std::string path = scenario_path(paths);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return Status(StatusCode::kNotFound,
                  path + ": no effective scenario (the benchmark groups simulated sequences only)");
  }
  return sim::load_scenario_file(path);
}

}  // namespace usvt::bench
