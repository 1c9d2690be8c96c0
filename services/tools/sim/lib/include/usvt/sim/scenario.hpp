#pragma once
// Scenario: everything that defines one simulated sequence, loaded from YAML through
// usvt::config::ConfigReader. A scenario file may start from a named preset ("preset: canal_bridge_rain") and
// override any key; every key is optional (defaults below) and unknown keys are errors naming the file, line
// and key.
//
//   name: my-seq            split: train|test        duration_s: 30       frames: 0 (0 = from duration)
//   seed: 1                 start_time_s: 1700000000
//   camera:  width_px height_px hfov_deg fps mount_height_m distortion[5] jpeg_quality
//   world:   waterway (wide_river|narrow_river|lake|canal|moat|dock) width_m bank_height_m
//            bridge_distances_m[] bridge_deck_height_m bridge_spans time_of_day (day|nightfall|night)
//            weather (clear|overcast|rain|snow|fog) fog_visibility_m glare lens_droplets
//            droplet_radius_frac[2] droplet_life_s[2]
//   ego:     speed_mps roll_amplitude_deg pitch_amplitude_deg sway_period_s heave_amplitude_m yaw_wander_deg
//            lateral_offset_m jolts_per_minute jolt_amplitude_deg
//   targets: ships boats vessels min_range_m max_range_m lit_fraction_at_night mean_speed_mps[3] moored
//            encounters encounter_near_m[2] encounter_gap_m[2]
//   radar:   rate_hz max_range_m hfov_deg vfov_deg range_resolution_m velocity_resolution_mps
//            angle_resolution_deg range_noise_m angle_noise_deg velocity_noise_mps power_noise_db
//            mean_points[3] mean_power_db[3] reference_range_m points_range_exponent power_range_slope_db
//            min_detection_probability water_clutter_per_scan bank_clutter_per_scan ghost_probability
//            time_offset_ms offset_in_calibration mount_offset_m[3]
//   nav:     gps_rate_hz gps_noise_m imu_rate_hz origin_latitude_deg origin_longitude_deg altitude_m
//            waterway_heading_deg magnetic_declination_deg
//   detections: miss_probability false_positives_per_frame jitter_fraction confidence_noise
//               min_confidence droplet_occlusion
// Per-class arrays are ordered ship, boat, vessel.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "usvt/common/config.hpp"
#include "usvt/common/status.hpp"

namespace usvt::sim {

enum class WaterwayType { kWideRiver, kNarrowRiver, kLake, kCanal, kMoat, kDock };
enum class TimeOfDay { kDay, kNightfall, kNight };
enum class Weather { kClear, kOvercast, kRain, kSnow, kFog };

const char* to_string(WaterwayType type);
const char* to_string(TimeOfDay time);
const char* to_string(Weather weather);

struct CameraConfig {
  int width_px = 1920;
  int height_px = 1080;
  double hfov_deg = 100.0;
  double fps = 30.0;
  double mount_height_m = 1.6;                                    // above the water line
  std::array<double, 5> distortion{-0.03, 0.005, 0.0, 0.0, 0.0};  // k1 k2 p1 p2 k3 (mild barrel)
  int jpeg_quality = 90;
};

struct WorldConfig {
  WaterwayType waterway = WaterwayType::kWideRiver;
  double width_m = 0.0;                    // 0: the waterway type's default
  double bank_height_m = 0.0;              // 0: the waterway type's default
  std::vector<double> bridge_distances_m;  // along the waterway from the ego's start [m]
  double bridge_deck_height_m = 6.0;       // underside of the deck above water [m]
  int bridge_spans = 3;                    // openings between pillars
  TimeOfDay time_of_day = TimeOfDay::kDay;
  Weather weather = Weather::kClear;
  double fog_visibility_m = 180.0;  // distance at which contrast falls to 1/e (fog only)
  bool glare = false;               // low sun ahead: bloom, flare and a sun path on the water
  int lens_droplets = 0;            // water droplets on the lens at any time
  std::array<double, 2> droplet_radius_frac{0.015, 0.05};  // droplet radius range, fraction of the width
  std::array<double, 2> droplet_life_s{2.0, 9.0};          // how long one droplet stays on the lens
};

struct EgoConfig {
  double speed_mps = 1.2;
  double roll_amplitude_deg = 1.5;
  double pitch_amplitude_deg = 1.0;
  double sway_period_s = 3.5;
  double heave_amplitude_m = 0.05;
  double yaw_wander_deg = 2.0;
  double lateral_offset_m = 0.0;  // start offset from the centre line, positive left [m]
  // Wave slams: sudden pitch (and half as much roll) jolts that rise in 0.1 s and die out in about 0.5 s,
  // at random times (0: none). They move boxes by tens of pixels between two frames.
  double jolts_per_minute = 0.0;
  double jolt_amplitude_deg = 3.0;
};

struct TargetsConfig {
  int ships = 2;
  int boats = 2;
  int vessels = 1;
  int moored = 0;  // extra static boats near the banks (docks)
  double min_range_m = 15.0;
  double max_range_m = 200.0;
  double lit_fraction_at_night = 0.6;
  std::array<double, 3> mean_speed_mps{0.97, 0.90, 2.57};
  // Scripted encounters (0: none): pairs of look-alike boats (one size, shape and paint) crossing the water
  // in opposite directions at two ranges, so that their bearings meet and the near one passes in front of
  // the far one in the image (docs/simulator.md, "Encounters").
  int encounters = 0;
  std::array<double, 2> encounter_near_m{30.0, 80.0};  // [min, max] range of the near boat when they meet
  std::array<double, 2> encounter_gap_m{15.0, 50.0};   // [min, max] how much farther the far boat is
};

struct RadarConfig {
  double rate_hz = 15.0;
  double max_range_m = 200.0;
  double hfov_deg = 110.0;
  double vfov_deg = 45.0;
  double range_resolution_m = 0.43;
  double velocity_resolution_mps = 0.27;
  double angle_resolution_deg = 0.8;
  double range_noise_m = 0.15;
  double angle_noise_deg = 0.3;
  double velocity_noise_mps = 0.08;
  double power_noise_db = 2.5;
  std::array<double, 3> mean_points{70.80, 30.02, 75.56};    // per object and scan at the reference range
  std::array<double, 3> mean_power_db{14.57, 11.62, 13.96};  // at the reference range
  double reference_range_m = 100.0;
  double points_range_exponent = 0.6;      // points ~ (reference / range)^exponent
  double power_range_slope_db = 4.0;       // power falls by this per decade of range
  double min_detection_probability = 0.7;  // object detection probability at max range
  double water_clutter_per_scan = 6.0;
  double bank_clutter_per_scan = 25.0;
  double ghost_probability = 0.15;    // chance per object and scan of a water-multipath ghost
  double time_offset_ms = 0.0;        // radar clock lags the camera clock by this
  bool offset_in_calibration = true;  // write the offset into the calibration file (else 0: to be estimated)
  std::array<double, 3> mount_offset_m{0.0, 0.0, -0.15};  // radar relative to the camera, body x/y/z [m]
  // Extrinsic error of the written calibration (a radar knocked out of alignment, a rough calibration): the
  // file's radar->camera transform is the true one after this turn (yaw, pitch, roll about the radar's z, y,
  // x) and shift (radar frame); the sensors keep the true geometry.
  std::array<double, 3> calibration_error_deg{0.0, 0.0, 0.0};
  std::array<double, 3> calibration_error_m{0.0, 0.0, 0.0};
};

struct NavConfig {
  double gps_rate_hz = 10.0;
  double gps_noise_m = 0.8;  // 1-sigma, clamped below 2.5 m
  double imu_rate_hz = 50.0;
  double origin_latitude_deg = 31.2304;
  double origin_longitude_deg = 121.4737;
  double altitude_m = 4.0;
  double waterway_heading_deg = 30.0;  // direction of the waterway axis, clockwise from north
  double magnetic_declination_deg = -5.5;
};

struct DetectionModelConfig {
  double miss_probability = 0.04;  // of a fully visible, large, close, daylight object
  double false_positives_per_frame = 0.15;
  double jitter_fraction = 0.03;  // box noise as a fraction of the box size (good conditions)
  double confidence_noise = 0.06;
  double min_confidence = 0.05;  // detections below this are not written
  // Lens droplets: 0 = a droplet touching the box scales its quality by 0.45; > 0 = by
  // (1 - droplet_occlusion x the fraction of the box the droplet covers), so a droplet over the whole box
  // hides the object from the detector for as long as it stays.
  double droplet_occlusion = 0.0;
};

struct Scenario {
  std::string name = "sim";
  std::string split = "train";
  double duration_s = 30.0;
  std::uint32_t frames = 0;  // overrides duration_s when > 0
  std::uint64_t seed = 1;
  double start_time_s = 1700000000.0;
  CameraConfig camera;
  WorldConfig world;
  EgoConfig ego;
  TargetsConfig targets;
  RadarConfig radar;
  NavConfig nav;
  DetectionModelConfig detections;

  [[nodiscard]] std::uint32_t frame_count() const;
};

// Reads every key (all optional) with `base` supplying defaults; a "preset" key replaces `base` by that
// preset first. Domain errors (width_px <= 0, unknown enum names, ...) are recorded on the reader.
Scenario read_scenario(config::ConfigReader& reader, const Scenario& base = Scenario{});

[[nodiscard]] Expected<Scenario> load_scenario_file(const std::string& path);
[[nodiscard]] Expected<Scenario> load_scenario_text(const std::string& yaml_text, const std::string& source);

// Named presets: the scenarios of the standard suite (deploy/scenarios/<name>.yaml holds the same text).
std::vector<std::string> preset_names();
// kNotFound listing the known names.
[[nodiscard]] Expected<std::string> preset_yaml(const std::string& name);
[[nodiscard]] Expected<Scenario> preset(const std::string& name);

// The scenario as YAML that load_scenario_text reads back to the same values.
std::string to_yaml(const Scenario& scenario);

// A fixed, named list of sequences. Seeds select the random draw; the definition stays fixed.
struct SuiteEntry {
  std::string sequence;  // sequence name in the dataset
  std::string preset;
  std::string split;  // train | test
  double duration_s = 30.0;
  int width_px = 0;  // 0: the preset's
  int height_px = 0;
};
std::vector<std::string> suite_names();  // "standard", "mini"
[[nodiscard]] Expected<std::vector<SuiteEntry>> suite(const std::string& name);

}  // namespace usvt::sim
