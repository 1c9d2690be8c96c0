#include "usvt/sim/scenario.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <utility>

namespace usvt::sim {

namespace {

template <typename Enum>
struct EnumName {
  Enum value;
  const char* name;
};

constexpr EnumName<WaterwayType> kWaterwayNames[] = {{WaterwayType::kWideRiver, "wide_river"},
                                                     {WaterwayType::kNarrowRiver, "narrow_river"},
                                                     {WaterwayType::kLake, "lake"},
                                                     {WaterwayType::kCanal, "canal"},
                                                     {WaterwayType::kMoat, "moat"},
                                                     {WaterwayType::kDock, "dock"}};
constexpr EnumName<TimeOfDay> kTimeNames[] = {
    {TimeOfDay::kDay, "day"}, {TimeOfDay::kNightfall, "nightfall"}, {TimeOfDay::kNight, "night"}};
constexpr EnumName<Weather> kWeatherNames[] = {{Weather::kClear, "clear"},
                                               {Weather::kOvercast, "overcast"},
                                               {Weather::kRain, "rain"},
                                               {Weather::kSnow, "snow"},
                                               {Weather::kFog, "fog"}};

template <typename Enum, std::size_t N>
const char* name_of(const EnumName<Enum> (&table)[N], Enum value) {
  for (const auto& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return "?";
}

template <typename Enum, std::size_t N>
Enum read_enum(config::ConfigReader& reader, const std::string& key, const EnumName<Enum> (&table)[N],
               Enum fallback) {
  const std::string text = reader.optional<std::string>(key, name_of(table, fallback));
  for (const auto& entry : table) {
    if (text == entry.name) return entry.value;
  }
  std::string known;
  for (const auto& entry : table)
    known += std::string(known.empty() ? "" : ", ") + entry.name;
  reader.reject(key, "unknown value '" + text + "' (one of: " + known + ")");
  return fallback;
}

template <std::size_t N>
std::array<double, N> read_array(config::ConfigReader& reader, const std::string& key,
                                 const std::array<double, N>& fallback) {
  const std::vector<double> values =
      reader.optional<std::vector<double>>(key, std::vector<double>(fallback.begin(), fallback.end()));
  if (values.size() != N) {
    reader.reject(key, "expected " + std::to_string(N) + " numbers, got " + std::to_string(values.size()));
    return fallback;
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i)
    out[i] = values[i];
  return out;
}

double positive(config::ConfigReader& reader, const std::string& key, double fallback) {
  const double value = reader.optional<double>(key, fallback);
  if (!(value > 0.0) || !std::isfinite(value)) {
    reader.reject(key, "must be a finite number > 0");
    return fallback;
  }
  return value;
}

double non_negative(config::ConfigReader& reader, const std::string& key, double fallback) {
  const double value = reader.optional<double>(key, fallback);
  if (!(value >= 0.0) || !std::isfinite(value)) {
    reader.reject(key, "must be a finite number >= 0");
    return fallback;
  }
  return value;
}

double probability(config::ConfigReader& reader, const std::string& key, double fallback) {
  const double value = reader.optional<double>(key, fallback);
  if (!(value >= 0.0 && value <= 1.0)) {
    reader.reject(key, "must be within [0, 1]");
    return fallback;
  }
  return value;
}

int count(config::ConfigReader& reader, const std::string& key, int fallback, int max_value) {
  const int value = reader.optional<int>(key, fallback);
  if (value < 0 || value > max_value) {
    reader.reject(key, "must be within [0, " + std::to_string(max_value) + "]");
    return fallback;
  }
  return value;
}

// Preset texts: overrides of the defaults. deploy/scenarios/<name>.yaml are exported from these.
const std::vector<std::pair<std::string, std::string>>& preset_table() {
  static const std::vector<std::pair<std::string, std::string>> table = {
      {"wide_river_day_clear",
       "world: {waterway: wide_river, time_of_day: day, weather: clear}\n"
       "targets: {ships: 3, boats: 2, vessels: 2}\n"},
      {"narrow_river_overcast",
       "world: {waterway: narrow_river, time_of_day: day, weather: overcast}\n"
       "ego: {speed_mps: 1.0}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 150}\n"},
      {"lake_day_glare",
       "world: {waterway: lake, time_of_day: day, weather: clear, glare: true}\n"
       "ego: {roll_amplitude_deg: 2.0, pitch_amplitude_deg: 1.5}\n"
       "targets: {ships: 2, boats: 3, vessels: 2}\n"},
      {"canal_bridge_rain",
       "world: {waterway: canal, time_of_day: day, weather: rain, lens_droplets: 6,\n"
       "        bridge_distances_m: [45, 140], bridge_deck_height_m: 4.5, bridge_spans: 3}\n"
       "ego: {speed_mps: 1.5}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}\n"},
      {"moat_nightfall",
       "world: {waterway: moat, time_of_day: nightfall, weather: clear, bridge_distances_m: [90]}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 170}\n"},
      {"dock_night",
       "world: {waterway: dock, time_of_day: night, weather: clear}\n"
       "ego: {speed_mps: 0.8}\n"
       "targets: {ships: 3, boats: 2, vessels: 1, moored: 3, lit_fraction_at_night: 0.6}\n"},
      {"wide_river_fog",
       "world: {waterway: wide_river, time_of_day: day, weather: fog, fog_visibility_m: 150}\n"
       "targets: {ships: 3, boats: 2, vessels: 1}\n"},
      {"wide_river_snow",
       "world: {waterway: wide_river, time_of_day: day, weather: snow, lens_droplets: 3}\n"
       "targets: {ships: 2, boats: 2, vessels: 2}\n"},
      {"narrow_river_night_rain",
       "world: {waterway: narrow_river, time_of_day: night, weather: rain, lens_droplets: 8}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 150, lit_fraction_at_night: 0.5}\n"},
      {"lake_nightfall_overcast",
       "world: {waterway: lake, time_of_day: nightfall, weather: overcast}\n"
       "targets: {ships: 2, boats: 3, vessels: 2}\n"},
      {"canal_day_sway",
       "world: {waterway: canal, time_of_day: day, weather: clear, bridge_distances_m: [60],\n"
       "        bridge_deck_height_m: 5.0, bridge_spans: 2}\n"
       "ego: {roll_amplitude_deg: 3.5, pitch_amplitude_deg: 2.5, sway_period_s: 2.8}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}\n"},
      {"moat_day_fog",
       "world: {waterway: moat, time_of_day: day, weather: fog, fog_visibility_m: 120}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 170}\n"},
      {"dock_day_overcast",
       "world: {waterway: dock, time_of_day: day, weather: overcast, bridge_distances_m: [160]}\n"
       "targets: {ships: 3, boats: 2, vessels: 2, moored: 3}\n"},
      {"lake_day_droplets",
       "world: {waterway: lake, time_of_day: day, weather: rain, lens_droplets: 12}\n"
       "ego: {roll_amplitude_deg: 2.5, pitch_amplitude_deg: 2.0}\n"
       "targets: {ships: 2, boats: 3, vessels: 2}\n"},
      // Camera failures for the fusion suite (docs/simulator.md, "Camera failures"): large droplets that
      // hide what is behind them for 1-5 s, wave slams, many boats crossing at different ranges.
      {"river_heavy_droplets",
       "world: {waterway: wide_river, time_of_day: day, weather: rain, lens_droplets: 5,\n"
       "        droplet_radius_frac: [0.04, 0.1], droplet_life_s: [1, 5]}\n"
       "targets: {ships: 2, boats: 3, vessels: 2}\n"
       "detections: {droplet_occlusion: 0.9}\n"},
      {"canal_heavy_droplets",
       "world: {waterway: canal, time_of_day: day, weather: overcast, lens_droplets: 4,\n"
       "        droplet_radius_frac: [0.04, 0.1], droplet_life_s: [1, 5]}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}\n"
       "detections: {droplet_occlusion: 0.9}\n"},
      {"lake_wave_slams",
       "world: {waterway: lake, time_of_day: day, weather: clear}\n"
       "ego: {roll_amplitude_deg: 2.0, pitch_amplitude_deg: 1.5, jolts_per_minute: 12, jolt_amplitude_deg: "
       "3.0}\n"
       "targets: {ships: 2, boats: 3, vessels: 2}\n"},
      {"narrow_river_wave_slams",
       "world: {waterway: narrow_river, time_of_day: day, weather: overcast}\n"
       "ego: {speed_mps: 1.0, jolts_per_minute: 10, jolt_amplitude_deg: 2.5}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 150}\n"},
      {"river_crossings",
       "world: {waterway: wide_river, time_of_day: day, weather: clear}\n"
       "targets: {ships: 1, boats: 6, vessels: 3, max_range_m: 160}\n"},
      {"dock_crossings",
       "world: {waterway: dock, time_of_day: day, weather: overcast}\n"
       "targets: {ships: 2, boats: 5, vessels: 2, moored: 2, max_range_m: 160}\n"},
      // Encounters (docs/simulator.md): look-alike boats crossing in front of each other at two ranges, where
      // the camera sees one box pass over the other and only the range tells them apart.
      {"river_encounters",
       "world: {waterway: wide_river, time_of_day: day, weather: clear}\n"
       "targets: {ships: 1, boats: 1, vessels: 1, encounters: 3}\n"},
      {"lake_encounters_overcast",
       "world: {waterway: lake, time_of_day: day, weather: overcast}\n"
       "targets: {ships: 1, boats: 1, vessels: 1, encounters: 3, encounter_near_m: [40, 100]}\n"},
      {"dock_encounters_nightfall",
       "world: {waterway: dock, time_of_day: nightfall, weather: clear}\n"
       "targets: {ships: 1, boats: 1, vessels: 0, moored: 2, encounters: 3, encounter_near_m: [25, 60]}\n"},
      {"river_encounters_rain",
       "world: {waterway: wide_river, time_of_day: day, weather: rain, lens_droplets: 4}\n"
       "targets: {ships: 1, boats: 1, vessels: 1, encounters: 3, encounter_gap_m: [10, 40]}\n"},
      {"lake_encounters_night",
       "world: {waterway: lake, time_of_day: night, weather: clear}\n"
       "targets: {ships: 1, boats: 1, vessels: 1, lit_fraction_at_night: 0.7, encounters: 3}\n"},
      {"dock_encounters_fog",
       "world: {waterway: dock, time_of_day: day, weather: fog, fog_visibility_m: 150}\n"
       "targets: {ships: 1, boats: 1, vessels: 0, moored: 2, encounters: 3, encounter_near_m: [25, 60]}\n"},
      // Radar faults: the calibration file is off (a radar knocked out of alignment, a rough calibration).
      {"river_radar_misaligned",
       "world: {waterway: wide_river, time_of_day: day, weather: overcast}\n"
       "radar: {calibration_error_deg: [1.5, 0.6, 0.3], calibration_error_m: [0.3, 0.2, 0.1]}\n"
       "targets: {ships: 2, boats: 3, vessels: 2}\n"},
      {"canal_radar_misaligned",
       "world: {waterway: canal, time_of_day: day, weather: clear}\n"
       "radar: {calibration_error_deg: [-2.0, -0.7, 0.4], calibration_error_m: [-0.2, 0.3, -0.1]}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}\n"},
      // A recording made for usvt-calib: a minute along a narrow river past boats moored on the banks,
      // so near targets are seen on both sides (docs/calibration.md).
      {"calibration_drive",
       "duration_s: 60\n"
       "world: {waterway: narrow_river, time_of_day: day, weather: clear}\n"
       "ego: {speed_mps: 1.0}\n"
       "targets: {ships: 1, boats: 3, vessels: 1, moored: 4, max_range_m: 100}\n"},
  };
  return table;
}

}  // namespace

const char* to_string(WaterwayType type) {
  return name_of(kWaterwayNames, type);
}
const char* to_string(TimeOfDay time) {
  return name_of(kTimeNames, time);
}
const char* to_string(Weather weather) {
  return name_of(kWeatherNames, weather);
}

std::uint32_t Scenario::frame_count() const {
  if (frames > 0) return frames;
  const double n = std::round(duration_s * camera.fps);
  return n < 1.0 ? 1U : static_cast<std::uint32_t>(n);
}

Scenario read_scenario(config::ConfigReader& reader, const Scenario& base_in) {
  Scenario base = base_in;
  if (reader.has("preset")) {
    const std::string name = reader.required<std::string>("preset");
    auto from_preset = preset(name);
    if (from_preset) {
      base = *from_preset;
    } else {
      reader.reject("preset", from_preset.status().message());
    }
  }
  Scenario s = base;
  s.name = reader.optional<std::string>("name", base.name);
  s.split = reader.optional<std::string>("split", base.split);
  if (s.split != "train" && s.split != "test") reader.reject("split", "must be 'train' or 'test'");
  s.duration_s = positive(reader, "duration_s", base.duration_s);
  s.frames = reader.optional<unsigned>("frames", base.frames);
  s.seed = reader.optional<unsigned long long>("seed", base.seed);
  s.start_time_s = non_negative(reader, "start_time_s", base.start_time_s);

  auto& cam = s.camera;
  cam.width_px = reader.optional<int>("camera.width_px", base.camera.width_px);
  cam.height_px = reader.optional<int>("camera.height_px", base.camera.height_px);
  if (cam.width_px < 64 || cam.width_px > 8192) reader.reject("camera.width_px", "must be within [64, 8192]");
  if (cam.height_px < 48 || cam.height_px > 8192)
    reader.reject("camera.height_px", "must be within [48, 8192]");
  cam.hfov_deg = positive(reader, "camera.hfov_deg", base.camera.hfov_deg);
  if (cam.hfov_deg >= 170.0) reader.reject("camera.hfov_deg", "must be < 170");
  cam.fps = positive(reader, "camera.fps", base.camera.fps);
  cam.mount_height_m = positive(reader, "camera.mount_height_m", base.camera.mount_height_m);
  cam.distortion = read_array(reader, "camera.distortion", base.camera.distortion);
  cam.jpeg_quality = reader.optional<int>("camera.jpeg_quality", base.camera.jpeg_quality);
  if (cam.jpeg_quality < 10 || cam.jpeg_quality > 100)
    reader.reject("camera.jpeg_quality", "must be 10..100");

  auto& w = s.world;
  w.waterway = read_enum(reader, "world.waterway", kWaterwayNames, base.world.waterway);
  w.width_m = non_negative(reader, "world.width_m", base.world.width_m);
  w.bank_height_m = non_negative(reader, "world.bank_height_m", base.world.bank_height_m);
  w.bridge_distances_m =
      reader.optional<std::vector<double>>("world.bridge_distances_m", base.world.bridge_distances_m);
  for (double d : w.bridge_distances_m) {
    if (!(d > 0.0)) reader.reject("world.bridge_distances_m", "distances must be > 0");
  }
  w.bridge_deck_height_m = positive(reader, "world.bridge_deck_height_m", base.world.bridge_deck_height_m);
  w.bridge_spans = count(reader, "world.bridge_spans", base.world.bridge_spans, 8);
  if (w.bridge_spans < 1) w.bridge_spans = 1;
  w.time_of_day = read_enum(reader, "world.time_of_day", kTimeNames, base.world.time_of_day);
  w.weather = read_enum(reader, "world.weather", kWeatherNames, base.world.weather);
  w.fog_visibility_m = positive(reader, "world.fog_visibility_m", base.world.fog_visibility_m);
  w.glare = reader.optional<bool>("world.glare", base.world.glare);
  w.lens_droplets = count(reader, "world.lens_droplets", base.world.lens_droplets, 64);
  w.droplet_radius_frac = read_array(reader, "world.droplet_radius_frac", base.world.droplet_radius_frac);
  if (!(w.droplet_radius_frac[0] > 0.0 && w.droplet_radius_frac[1] >= w.droplet_radius_frac[0] &&
        w.droplet_radius_frac[1] <= 0.5))
    reader.reject("world.droplet_radius_frac", "expected [min, max] with 0 < min <= max <= 0.5");
  w.droplet_life_s = read_array(reader, "world.droplet_life_s", base.world.droplet_life_s);
  if (!(w.droplet_life_s[0] > 0.0 && w.droplet_life_s[1] >= w.droplet_life_s[0]))
    reader.reject("world.droplet_life_s", "expected [min, max] with 0 < min <= max");

  auto& e = s.ego;
  e.speed_mps = non_negative(reader, "ego.speed_mps", base.ego.speed_mps);
  e.roll_amplitude_deg = non_negative(reader, "ego.roll_amplitude_deg", base.ego.roll_amplitude_deg);
  e.pitch_amplitude_deg = non_negative(reader, "ego.pitch_amplitude_deg", base.ego.pitch_amplitude_deg);
  e.sway_period_s = positive(reader, "ego.sway_period_s", base.ego.sway_period_s);
  e.heave_amplitude_m = non_negative(reader, "ego.heave_amplitude_m", base.ego.heave_amplitude_m);
  e.yaw_wander_deg = non_negative(reader, "ego.yaw_wander_deg", base.ego.yaw_wander_deg);
  e.lateral_offset_m = reader.optional<double>("ego.lateral_offset_m", base.ego.lateral_offset_m);
  e.jolts_per_minute = non_negative(reader, "ego.jolts_per_minute", base.ego.jolts_per_minute);
  e.jolt_amplitude_deg = non_negative(reader, "ego.jolt_amplitude_deg", base.ego.jolt_amplitude_deg);

  auto& t = s.targets;
  t.ships = count(reader, "targets.ships", base.targets.ships, 40);
  t.boats = count(reader, "targets.boats", base.targets.boats, 40);
  t.vessels = count(reader, "targets.vessels", base.targets.vessels, 40);
  t.moored = count(reader, "targets.moored", base.targets.moored, 40);
  t.min_range_m = positive(reader, "targets.min_range_m", base.targets.min_range_m);
  t.max_range_m = positive(reader, "targets.max_range_m", base.targets.max_range_m);
  if (t.max_range_m <= t.min_range_m) reader.reject("targets.max_range_m", "must be > targets.min_range_m");
  t.lit_fraction_at_night =
      probability(reader, "targets.lit_fraction_at_night", base.targets.lit_fraction_at_night);
  t.mean_speed_mps = read_array(reader, "targets.mean_speed_mps", base.targets.mean_speed_mps);
  t.encounters = count(reader, "targets.encounters", base.targets.encounters, 10);
  t.encounter_near_m = read_array(reader, "targets.encounter_near_m", base.targets.encounter_near_m);
  if (!(t.encounter_near_m[0] >= 10.0 && t.encounter_near_m[1] >= t.encounter_near_m[0]))
    reader.reject("targets.encounter_near_m", "expected [min, max] with 10 <= min <= max");
  t.encounter_gap_m = read_array(reader, "targets.encounter_gap_m", base.targets.encounter_gap_m);
  if (!(t.encounter_gap_m[0] >= 5.0 && t.encounter_gap_m[1] >= t.encounter_gap_m[0]))
    reader.reject("targets.encounter_gap_m", "expected [min, max] with 5 <= min <= max");

  auto& r = s.radar;
  const RadarConfig& rb = base.radar;
  r.rate_hz = positive(reader, "radar.rate_hz", rb.rate_hz);
  r.max_range_m = positive(reader, "radar.max_range_m", rb.max_range_m);
  r.hfov_deg = positive(reader, "radar.hfov_deg", rb.hfov_deg);
  r.vfov_deg = positive(reader, "radar.vfov_deg", rb.vfov_deg);
  r.range_resolution_m = positive(reader, "radar.range_resolution_m", rb.range_resolution_m);
  r.velocity_resolution_mps = positive(reader, "radar.velocity_resolution_mps", rb.velocity_resolution_mps);
  r.angle_resolution_deg = positive(reader, "radar.angle_resolution_deg", rb.angle_resolution_deg);
  r.range_noise_m = non_negative(reader, "radar.range_noise_m", rb.range_noise_m);
  r.angle_noise_deg = non_negative(reader, "radar.angle_noise_deg", rb.angle_noise_deg);
  r.velocity_noise_mps = non_negative(reader, "radar.velocity_noise_mps", rb.velocity_noise_mps);
  r.power_noise_db = non_negative(reader, "radar.power_noise_db", rb.power_noise_db);
  r.mean_points = read_array(reader, "radar.mean_points", rb.mean_points);
  r.mean_power_db = read_array(reader, "radar.mean_power_db", rb.mean_power_db);
  r.reference_range_m = positive(reader, "radar.reference_range_m", rb.reference_range_m);
  r.points_range_exponent = non_negative(reader, "radar.points_range_exponent", rb.points_range_exponent);
  r.power_range_slope_db = non_negative(reader, "radar.power_range_slope_db", rb.power_range_slope_db);
  r.min_detection_probability =
      probability(reader, "radar.min_detection_probability", rb.min_detection_probability);
  r.water_clutter_per_scan = non_negative(reader, "radar.water_clutter_per_scan", rb.water_clutter_per_scan);
  r.bank_clutter_per_scan = non_negative(reader, "radar.bank_clutter_per_scan", rb.bank_clutter_per_scan);
  r.ghost_probability = probability(reader, "radar.ghost_probability", rb.ghost_probability);
  r.time_offset_ms = reader.optional<double>("radar.time_offset_ms", rb.time_offset_ms);
  r.offset_in_calibration = reader.optional<bool>("radar.offset_in_calibration", rb.offset_in_calibration);
  r.mount_offset_m = read_array(reader, "radar.mount_offset_m", rb.mount_offset_m);
  r.calibration_error_deg = read_array(reader, "radar.calibration_error_deg", rb.calibration_error_deg);
  r.calibration_error_m = read_array(reader, "radar.calibration_error_m", rb.calibration_error_m);

  auto& n = s.nav;
  n.gps_rate_hz = positive(reader, "nav.gps_rate_hz", base.nav.gps_rate_hz);
  n.gps_noise_m = non_negative(reader, "nav.gps_noise_m", base.nav.gps_noise_m);
  n.imu_rate_hz = positive(reader, "nav.imu_rate_hz", base.nav.imu_rate_hz);
  n.origin_latitude_deg = reader.optional<double>("nav.origin_latitude_deg", base.nav.origin_latitude_deg);
  n.origin_longitude_deg = reader.optional<double>("nav.origin_longitude_deg", base.nav.origin_longitude_deg);
  if (std::abs(n.origin_latitude_deg) > 80.0)
    reader.reject("nav.origin_latitude_deg", "must be within [-80, 80]");
  n.altitude_m = reader.optional<double>("nav.altitude_m", base.nav.altitude_m);
  n.waterway_heading_deg = reader.optional<double>("nav.waterway_heading_deg", base.nav.waterway_heading_deg);
  n.magnetic_declination_deg =
      reader.optional<double>("nav.magnetic_declination_deg", base.nav.magnetic_declination_deg);

  auto& d = s.detections;
  const DetectionModelConfig& db = base.detections;
  d.miss_probability = probability(reader, "detections.miss_probability", db.miss_probability);
  d.false_positives_per_frame =
      non_negative(reader, "detections.false_positives_per_frame", db.false_positives_per_frame);
  d.jitter_fraction = non_negative(reader, "detections.jitter_fraction", db.jitter_fraction);
  d.confidence_noise = non_negative(reader, "detections.confidence_noise", db.confidence_noise);
  d.min_confidence = probability(reader, "detections.min_confidence", db.min_confidence);
  d.droplet_occlusion = probability(reader, "detections.droplet_occlusion", db.droplet_occlusion);
  return s;
}

Expected<Scenario> load_scenario_text(const std::string& yaml_text, const std::string& source) {
  auto reader = config::ConfigReader::from_string(yaml_text, source);
  if (!reader) return reader.status();
  Scenario s = read_scenario(*reader);
  USVT_RETURN_IF_ERROR(reader->finish());
  return s;
}

Expected<Scenario> load_scenario_file(const std::string& path) {
  auto reader = config::ConfigReader::from_file(path);
  if (!reader) return reader.status();
  Scenario s = read_scenario(*reader);
  USVT_RETURN_IF_ERROR(reader->finish());
  return s;
}

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& entry : preset_table())
    names.push_back(entry.first);
  return names;
}

Expected<std::string> preset_yaml(const std::string& name) {
  for (const auto& entry : preset_table()) {
    if (entry.first == name) return "# usvt-sim preset\nname: " + name + "\n" + entry.second;
  }
  std::string known;
  for (const auto& entry : preset_table())
    known += (known.empty() ? "" : ", ") + entry.first;
  return error(StatusCode::kNotFound, "unknown preset '" + name + "' (known: " + known + ")");
}

Expected<Scenario> preset(const std::string& name) {
  auto text = preset_yaml(name);
  if (!text) return text.status();
  auto reader = config::ConfigReader::from_string(*text, "preset " + name);
  if (!reader) return reader.status();
  Scenario s = read_scenario(*reader, Scenario{});
  USVT_RETURN_IF_ERROR(reader->finish());
  return s;
}

namespace {

std::string list(const double* values, std::size_t n) {
  std::ostringstream out;
  out.precision(17);
  out << '[';
  for (std::size_t i = 0; i < n; ++i)
    out << (i ? ", " : "") << values[i];
  out << ']';
  return out.str();
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  std::ostringstream out;
  out.precision(17);
  out << "name: " << s.name << "\nsplit: " << s.split << "\nduration_s: " << s.duration_s
      << "\nframes: " << s.frames << "\nseed: " << s.seed << "\nstart_time_s: " << s.start_time_s << "\n";
  const auto& c = s.camera;
  out << "camera:\n  width_px: " << c.width_px << "\n  height_px: " << c.height_px
      << "\n  hfov_deg: " << c.hfov_deg << "\n  fps: " << c.fps << "\n  mount_height_m: " << c.mount_height_m
      << "\n  distortion: " << list(c.distortion.data(), 5) << "\n  jpeg_quality: " << c.jpeg_quality << "\n";
  const auto& w = s.world;
  out << "world:\n  waterway: " << to_string(w.waterway) << "\n  width_m: " << w.width_m
      << "\n  bank_height_m: " << w.bank_height_m
      << "\n  bridge_distances_m: " << list(w.bridge_distances_m.data(), w.bridge_distances_m.size())
      << "\n  bridge_deck_height_m: " << w.bridge_deck_height_m << "\n  bridge_spans: " << w.bridge_spans
      << "\n  time_of_day: " << to_string(w.time_of_day) << "\n  weather: " << to_string(w.weather)
      << "\n  fog_visibility_m: " << w.fog_visibility_m << "\n  glare: " << (w.glare ? "true" : "false")
      << "\n  lens_droplets: " << w.lens_droplets
      << "\n  droplet_radius_frac: " << list(w.droplet_radius_frac.data(), 2)
      << "\n  droplet_life_s: " << list(w.droplet_life_s.data(), 2) << "\n";
  const auto& e = s.ego;
  out << "ego:\n  speed_mps: " << e.speed_mps << "\n  roll_amplitude_deg: " << e.roll_amplitude_deg
      << "\n  pitch_amplitude_deg: " << e.pitch_amplitude_deg << "\n  sway_period_s: " << e.sway_period_s
      << "\n  heave_amplitude_m: " << e.heave_amplitude_m << "\n  yaw_wander_deg: " << e.yaw_wander_deg
      << "\n  lateral_offset_m: " << e.lateral_offset_m << "\n  jolts_per_minute: " << e.jolts_per_minute
      << "\n  jolt_amplitude_deg: " << e.jolt_amplitude_deg << "\n";
  const auto& t = s.targets;
  out << "targets:\n  ships: " << t.ships << "\n  boats: " << t.boats << "\n  vessels: " << t.vessels
      << "\n  moored: " << t.moored << "\n  min_range_m: " << t.min_range_m
      << "\n  max_range_m: " << t.max_range_m << "\n  lit_fraction_at_night: " << t.lit_fraction_at_night
      << "\n  mean_speed_mps: " << list(t.mean_speed_mps.data(), 3) << "\n";
  // Only when used, so scenario files without encounters read as before.
  if (t.encounters > 0) {
    out << "  encounters: " << t.encounters << "\n  encounter_near_m: " << list(t.encounter_near_m.data(), 2)
        << "\n  encounter_gap_m: " << list(t.encounter_gap_m.data(), 2) << "\n";
  }
  const auto& r = s.radar;
  out << "radar:\n  rate_hz: " << r.rate_hz << "\n  max_range_m: " << r.max_range_m
      << "\n  hfov_deg: " << r.hfov_deg << "\n  vfov_deg: " << r.vfov_deg
      << "\n  range_resolution_m: " << r.range_resolution_m
      << "\n  velocity_resolution_mps: " << r.velocity_resolution_mps
      << "\n  angle_resolution_deg: " << r.angle_resolution_deg << "\n  range_noise_m: " << r.range_noise_m
      << "\n  angle_noise_deg: " << r.angle_noise_deg << "\n  velocity_noise_mps: " << r.velocity_noise_mps
      << "\n  power_noise_db: " << r.power_noise_db << "\n  mean_points: " << list(r.mean_points.data(), 3)
      << "\n  mean_power_db: " << list(r.mean_power_db.data(), 3)
      << "\n  reference_range_m: " << r.reference_range_m
      << "\n  points_range_exponent: " << r.points_range_exponent
      << "\n  power_range_slope_db: " << r.power_range_slope_db
      << "\n  min_detection_probability: " << r.min_detection_probability
      << "\n  water_clutter_per_scan: " << r.water_clutter_per_scan
      << "\n  bank_clutter_per_scan: " << r.bank_clutter_per_scan
      << "\n  ghost_probability: " << r.ghost_probability << "\n  time_offset_ms: " << r.time_offset_ms
      << "\n  offset_in_calibration: " << (r.offset_in_calibration ? "true" : "false")
      << "\n  mount_offset_m: " << list(r.mount_offset_m.data(), 3)
      << "\n  calibration_error_deg: " << list(r.calibration_error_deg.data(), 3)
      << "\n  calibration_error_m: " << list(r.calibration_error_m.data(), 3) << "\n";
  const auto& n = s.nav;
  out << "nav:\n  gps_rate_hz: " << n.gps_rate_hz << "\n  gps_noise_m: " << n.gps_noise_m
      << "\n  imu_rate_hz: " << n.imu_rate_hz << "\n  origin_latitude_deg: " << n.origin_latitude_deg
      << "\n  origin_longitude_deg: " << n.origin_longitude_deg << "\n  altitude_m: " << n.altitude_m
      << "\n  waterway_heading_deg: " << n.waterway_heading_deg
      << "\n  magnetic_declination_deg: " << n.magnetic_declination_deg << "\n";
  const auto& d = s.detections;
  out << "detections:\n  miss_probability: " << d.miss_probability
      << "\n  false_positives_per_frame: " << d.false_positives_per_frame
      << "\n  jitter_fraction: " << d.jitter_fraction << "\n  confidence_noise: " << d.confidence_noise
      << "\n  min_confidence: " << d.min_confidence << "\n  droplet_occlusion: " << d.droplet_occlusion
      << "\n";
  return out.str();
}

std::vector<std::string> suite_names() {
  return {"standard", "mini", "fusion", "encounters"};
}

Expected<std::vector<SuiteEntry>> suite(const std::string& name) {
  if (name == "standard") {
    // 14 sequences, 7 train and 7 test; every waterway, time of day and weather, glare, droplets, bridges.
    return std::vector<SuiteEntry>{
        {"sim-wide-river-day", "wide_river_day_clear", "train", 40.0},
        {"sim-narrow-river-overcast", "narrow_river_overcast", "train", 30.0},
        {"sim-lake-glare", "lake_day_glare", "train", 30.0},
        {"sim-canal-bridge-rain", "canal_bridge_rain", "train", 40.0},
        {"sim-moat-nightfall", "moat_nightfall", "train", 30.0},
        {"sim-dock-night", "dock_night", "train", 30.0},
        {"sim-wide-river-fog", "wide_river_fog", "train", 30.0},
        {"sim-wide-river-snow", "wide_river_snow", "test", 30.0},
        {"sim-narrow-river-night-rain", "narrow_river_night_rain", "test", 30.0},
        {"sim-lake-nightfall-overcast", "lake_nightfall_overcast", "test", 30.0},
        {"sim-canal-sway-bridge", "canal_day_sway", "test", 40.0},
        {"sim-moat-fog", "moat_day_fog", "test", 30.0},
        {"sim-dock-overcast", "dock_day_overcast", "test", 40.0},
        {"sim-lake-droplets", "lake_day_droplets", "test", 30.0},
    };
  }
  if (name == "mini") {
    return std::vector<SuiteEntry>{
        {"mini-wide-river-day", "wide_river_day_clear", "train", 4.0, 960, 540},
        {"mini-canal-bridge-rain", "canal_bridge_rain", "train", 4.0, 960, 540},
        {"mini-dock-night", "dock_night", "test", 4.0, 960, 540},
        {"mini-lake-glare", "lake_day_glare", "test", 4.0, 960, 540},
    };
  }
  if (name == "fusion") {
    // 16 sequences of 30 s, 8 train and 8 test, one of each condition group per split (docs/fusion.md):
    // clear, night, fog/rain/snow, droplets, bridge, sway, crossings, radar faults; other waterways on the
    // test side.
    return std::vector<SuiteEntry>{
        {"fus-wide-river-day", "wide_river_day_clear", "train", 30.0},
        {"fus-dock-night", "dock_night", "train", 30.0},
        {"fus-wide-river-fog", "wide_river_fog", "train", 30.0},
        {"fus-river-droplets", "river_heavy_droplets", "train", 30.0},
        {"fus-canal-bridge-rain", "canal_bridge_rain", "train", 30.0},
        {"fus-lake-slams", "lake_wave_slams", "train", 30.0},
        {"fus-river-crossings", "river_crossings", "train", 30.0},
        {"fus-river-misaligned", "river_radar_misaligned", "train", 30.0},
        {"fus-narrow-river-overcast", "narrow_river_overcast", "test", 30.0},
        {"fus-narrow-river-night-rain", "narrow_river_night_rain", "test", 30.0},
        {"fus-moat-fog", "moat_day_fog", "test", 30.0},
        {"fus-canal-droplets", "canal_heavy_droplets", "test", 30.0},
        {"fus-moat-bridge", "moat_nightfall", "test", 30.0},
        {"fus-narrow-river-slams", "narrow_river_wave_slams", "test", 30.0},
        {"fus-dock-crossings", "dock_crossings", "test", 30.0},
        {"fus-canal-misaligned", "canal_radar_misaligned", "test", 30.0},
    };
  }
  if (name == "encounters") {
    // 6 sequences of 30 s, 3 train and 3 test: three meetings of look-alike boats at two ranges in each
    // (docs/simulator.md, "Encounters"); the test half in other weather and light than the train half.
    return std::vector<SuiteEntry>{
        {"enc-river-day", "river_encounters", "train", 30.0},
        {"enc-lake-overcast", "lake_encounters_overcast", "train", 30.0},
        {"enc-dock-nightfall", "dock_encounters_nightfall", "train", 30.0},
        {"enc-river-rain", "river_encounters_rain", "test", 30.0},
        {"enc-lake-night", "lake_encounters_night", "test", 30.0},
        {"enc-dock-fog", "dock_encounters_fog", "test", 30.0},
    };
  }
  return error(StatusCode::kNotFound,
               "unknown suite '" + name + "' (known: standard, mini, fusion, encounters)");
}

}  // namespace usvt::sim
