#pragma once
// Condition groups of simulated sequences, taken from the effective scenario the simulator writes next to
// each sequence (images/<split>/<seq>/usvt-sim.yaml). A sequence may belong to several groups (a night rain
// sequence with droplets is in "night", "fog/rain/snow" and "droplets"); "clear" holds the sequences in
// none of the others.

#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/sim/scenario.hpp"

namespace usvt::bench {

enum class ConditionGroup {
  kClear,
  kNight,
  kWeather,
  kDroplets,
  kBridge,
  kSway,
  kCrossings,
  kRadarFaults,
  kEncounters
};
constexpr int kNumConditionGroups = 9;

// "clear", "night", "fog/rain/snow", "droplets", "bridge", "sway", "crossings", "radar faults", "encounters".
const char* to_string(ConditionGroup group);
std::vector<ConditionGroup> all_condition_groups();

struct ConditionConfig {
  // A sequence is in "bridge" when the ego comes within this distance of a bridge (the bridge then covers a
  // large part of the image and occludes targets) [m].
  double bridge_near_m = 80.0;
  // "sway": wave slams (ego.jolts_per_minute > 0) or a roll amplitude of at least this [deg].
  double sway_roll_deg = 3.0;
  // "crossings": at least this many moving targets (boats crossing and meeting at different ranges).
  int crossings_min_targets = 9;
};

// night:          time of day night or nightfall
// fog/rain/snow:  weather fog, rain or snow
// droplets:       lens droplets > 0
// bridge:         min distance from the ego to a bridge during the sequence <= bridge_near_m
// sway:           wave slams, or roll amplitude >= sway_roll_deg
// crossings:      ships + boats + vessels >= crossings_min_targets
// radar faults:   the calibration file's radar extrinsic is off (radar.calibration_error_deg / _m)
// encounters:     scripted meetings of look-alike boats at two ranges (targets.encounters > 0)
// clear:          none of the above (day, clear or overcast, possibly glare)
std::vector<ConditionGroup> condition_groups(const sim::Scenario& scenario,
                                             const ConditionConfig& config = {});

// Path of the effective scenario of a sequence.
std::string scenario_path(const dataset::SequencePaths& paths);

// kNotFound naming the file when the sequence has no usvt-sim.yaml (not a simulated sequence).
[[nodiscard]] Expected<sim::Scenario> load_sequence_scenario(const dataset::SequencePaths& paths);

}  // namespace usvt::bench
