#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/geometry/angles.hpp"
#include "usvt/sim/generator.hpp"
#include "usvt/sim/random.hpp"
#include "usvt/sim/scenario.hpp"
#include "usvt/sim/sensors.hpp"
#include "usvt/sim/stats.hpp"
#include "usvt/sim/view.hpp"
#include "usvt/sim/world.hpp"

namespace fs = std::filesystem;
using usvt::sim::Scenario;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("usvt_sim_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

Scenario small_scenario(const std::string& preset, std::uint32_t frames, std::uint64_t seed) {
  auto s = usvt::sim::preset(preset);
  REQUIRE(s.has_value());
  s->name = "test-" + preset;
  s->frames = frames;
  s->seed = seed;
  s->camera.width_px = 320;
  s->camera.height_px = 180;
  return *s;
}

double iou(const usvt::BoxTlwh& a, const usvt::BoxTlwh& b) {
  const double w = std::min(a.right(), b.right()) - std::max(a.left, b.left);
  const double h = std::min(a.bottom(), b.bottom()) - std::max(a.top, b.top);
  if (w <= 0 || h <= 0) return 0.0;
  return w * h / (a.area() + b.area() - w * h);
}

}  // namespace

TEST_CASE("random draws come from the engine's raw bits", "[sim]") {
  usvt::sim::Rng a(42), b(42);
  std::mt19937_64 raw(42);
  for (int i = 0; i < 100; ++i) {
    const double u = a.uniform();
    REQUIRE(u == static_cast<double>(raw() >> 11) * (1.0 / 9007199254740992.0));
    REQUIRE(u == b.uniform());
  }
  SECTION("normal and poisson have the requested moments") {
    usvt::sim::Rng rng(7);
    double sum = 0, sum2 = 0, psum = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double v = rng.normal(2.0, 3.0);
      sum += v;
      sum2 += v * v;
      psum += rng.poisson(4.5);
    }
    const double mean = sum / n;
    CHECK(mean == Approx(2.0).margin(0.03));
    CHECK(std::sqrt(sum2 / n - mean * mean) == Approx(3.0).margin(0.03));
    CHECK(psum / n == Approx(4.5).margin(0.03));
  }
  SECTION("uniform_int stays in range and hits both ends") {
    usvt::sim::Rng rng(3);
    std::set<int> seen;
    for (int i = 0; i < 1000; ++i) {
      const int v = rng.uniform_int(-2, 2);
      REQUIRE(v >= -2);
      REQUIRE(v <= 2);
      seen.insert(v);
    }
    CHECK(seen.size() == 5);
  }
}

TEST_CASE("scenario YAML: presets, overrides and named errors", "[sim]") {
  auto s = usvt::sim::load_scenario_text("preset: canal_bridge_rain\nworld: {weather: fog}\nduration_s: 12\n",
                                         "t.yaml");
  REQUIRE(s.has_value());
  CHECK(s->world.waterway == usvt::sim::WaterwayType::kCanal);
  CHECK(s->world.weather == usvt::sim::Weather::kFog);
  CHECK(s->world.bridge_distances_m.size() == 2);
  CHECK(s->frame_count() == 360);

  SECTION("an unknown key is named") {
    auto bad = usvt::sim::load_scenario_text("world: {wether: fog}\n", "t.yaml");
    REQUIRE_FALSE(bad.has_value());
    CHECK_THAT(bad.status().message(), Catch::Contains("wether"));
  }
  SECTION("an unknown enum value is named with the choices") {
    auto bad = usvt::sim::load_scenario_text("world: {weather: hail}\n", "t.yaml");
    REQUIRE_FALSE(bad.has_value());
    CHECK_THAT(bad.status().message(), Catch::Contains("world.weather") && Catch::Contains("hail"));
  }
  SECTION("an unknown preset is named") {
    auto bad = usvt::sim::load_scenario_text("preset: nope\n", "t.yaml");
    REQUIRE_FALSE(bad.has_value());
    CHECK_THAT(bad.status().message(), Catch::Contains("nope"));
  }
  SECTION("to_yaml reads back to the same scenario") {
    auto again = usvt::sim::load_scenario_text(usvt::sim::to_yaml(*s), "round trip");
    REQUIRE(again.has_value());
    CHECK(usvt::sim::to_yaml(*again) == usvt::sim::to_yaml(*s));
  }
}

TEST_CASE("deploy/scenarios holds the built-in presets", "[sim]") {
  for (const auto& name : usvt::sim::preset_names()) {
    const fs::path path = fs::path(USVT_SOURCE_DIR) / "deploy" / "scenarios" / (name + ".yaml");
    INFO(path.string());
    REQUIRE(fs::exists(path));
    CHECK(read_all(path) == *usvt::sim::preset_yaml(name));
    CHECK(usvt::sim::load_scenario_file(path.string()).has_value());
  }
}

TEST_CASE("the standard suite covers every waterway, time and weather in train and test halves", "[sim]") {
  auto suite = usvt::sim::suite_scenarios("standard", 1);
  REQUIRE(suite.has_value());
  CHECK(suite->size() >= 12);
  std::set<int> waterways, times, weathers;
  int train = 0, test = 0;
  bool glare = false, droplets = false, bridges = false;
  std::set<std::string> names;
  for (const auto& s : *suite) {
    waterways.insert(static_cast<int>(s.world.waterway));
    times.insert(static_cast<int>(s.world.time_of_day));
    weathers.insert(static_cast<int>(s.world.weather));
    (s.split == "train" ? train : test) += 1;
    glare = glare || s.world.glare;
    droplets = droplets || s.world.lens_droplets > 0;
    bridges = bridges || !s.world.bridge_distances_m.empty();
    CHECK(s.duration_s >= 20.0);
    CHECK(s.duration_s <= 60.0);
    names.insert(s.name);
  }
  CHECK(waterways.size() == 6);
  CHECK(times.size() == 3);
  CHECK(weathers.size() == 5);
  CHECK(train == test);
  CHECK((glare && droplets && bridges));
  CHECK(names.size() == suite->size());
  SECTION("seeds change the draw, not the definition") {
    auto other = usvt::sim::suite_scenarios("standard", 2);
    REQUIRE(other->size() == suite->size());
    CHECK((*other)[0].name == (*suite)[0].name);
    CHECK((*other)[0].seed != (*suite)[0].seed);
  }
  CHECK_FALSE(usvt::sim::suite_scenarios("huge", 1).has_value());
}

TEST_CASE("a seed gives byte-identical sequences, another seed a different one", "[sim]") {
  const Scenario s = small_scenario("canal_bridge_rain", 12, 5);
  const fs::path a = temp_dir("det_a"), b = temp_dir("det_b"), c = temp_dir("det_c");
  REQUIRE(usvt::sim::generate_sequence(s, a.string()).has_value());
  REQUIRE(usvt::sim::generate_sequence(s, b.string()).has_value());
  Scenario other = s;
  other.seed = 6;
  REQUIRE(usvt::sim::generate_sequence(other, c.string()).has_value());
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), a);
    INFO(rel.string());
    REQUIRE(fs::exists(b / rel));
    CHECK(read_all(entry.path()) == read_all(b / rel));
    ++files;
  }
  CHECK(files > 12 + 6 + 5);  // images, radar files, annotations and sensors
  const std::string gt_rel = "images/train/" + s.name + "/gt/gt.txt";
  CHECK(read_all(a / gt_rel) != read_all(c / gt_rel));
}

TEST_CASE("the written sequence reads back through usvt::dataset", "[sim]") {
  const Scenario s = small_scenario("dock_night", 30, 11);
  const fs::path root = temp_dir("readback");
  auto report = usvt::sim::generate_sequence(s, root.string());
  REQUIRE(report.has_value());
  auto ds = usvt::dataset::Dataset::open(root.string());
  REQUIRE(ds.has_value());
  REQUIRE(ds->sequences().size() == 1);
  const auto& seq = ds->sequences().front();
  auto info = usvt::dataset::read_seqinfo(seq.seqinfo);
  REQUIRE(info.has_value());
  CHECK(info->seq_length == 30);
  CHECK(info->im_width_px == 320);
  CHECK(info->frame_rate_hz == 30.0);
  for (std::uint32_t f = 1; f <= 30; ++f)
    CHECK(fs::exists(seq.image_in(*info, f)));

  usvt::dataset::ParseReport parse;
  auto gt = usvt::dataset::read_gt(seq.gt, usvt::dataset::ClassNumbering::kOneBased, &parse);
  REQUIRE(gt.has_value());
  CHECK(gt->rows.size() == report->gt_rows);
  CHECK(report->gt_rows > 0);
  auto det = usvt::dataset::read_det(seq.det, &parse);
  REQUIRE(det.has_value());
  CHECK(det->rows.size() == report->det_rows);
  const auto radar_frames = usvt::dataset::radar_frames(seq);
  CHECK(radar_frames.size() == report->radar_scans);
  CHECK(radar_frames.size() == 15);  // 15 Hz over 1 s of 30 Hz frames
  std::size_t points = 0;
  bool labelled = false;
  for (auto f : radar_frames) {
    usvt::dataset::RadarCsvReadOptions options;
    options.label_numbering = usvt::dataset::ClassNumbering::kOneBased;
    auto scan = usvt::dataset::read_radar_csv(seq.radar(f), options, &parse);
    REQUIRE(scan.has_value());
    points += scan->points.size();
    for (const auto& p : scan->points) {
      labelled = labelled || (p.label >= 0 && p.instance > 0);
      REQUIRE((p.flags & usvt::kPointHasCompVelocity) != 0);
      REQUIRE(p.range_m <= 200.0F);
    }
  }
  CHECK(points == report->radar_points);
  CHECK(labelled);
  auto gps = usvt::dataset::read_gps_csv(seq.gps, &parse);
  REQUIRE(gps.has_value());
  CHECK(gps->size() == report->gps_fixes);
  CHECK(gps->size() == 10);
  auto imu = usvt::dataset::read_imu_csv(seq.imu, &parse);
  REQUIRE(imu.has_value());
  CHECK(imu->size() == report->imu_samples);
  CHECK(imu->size() == 50);
  auto calib = usvt::dataset::load_calibration(seq, *info);
  REQUIRE(calib.has_value());
  auto rig = usvt::sim::SensorRig::make(s);
  REQUIRE(rig.has_value());
  for (std::size_t i = 0; i < 9; ++i)
    CHECK(calib->camera_matrix[i] == Approx(rig->calibration().camera_matrix[i]));
  CHECK(parse.bad_rows() == 0);
  INFO(parse.summary());
  CHECK(parse.warnings() == 0);
}

TEST_CASE("radar statistics of a generated sequence are within 25 % of the configured class averages",
          "[sim]") {
  // Twelve targets around the reference range; per-sequence class averages vary with the draw (occlusion,
  // close passes), about +-25 % for a sequence of this size.
  Scenario s = small_scenario("lake_day_glare", 0, 2);
  s.duration_s = 20.0;
  s.targets.ships = 4;
  s.targets.boats = 4;
  s.targets.vessels = 4;
  s.targets.min_range_m = 40.0;
  s.targets.max_range_m = 160.0;
  const fs::path root = temp_dir("radar_stats");
  usvt::sim::GenerateOptions options;
  options.write_images = false;
  REQUIRE(usvt::sim::generate_sequence(s, root.string(), options).has_value());
  auto stats = usvt::sim::compute_stats(root.string());
  REQUIRE(stats.has_value());
  for (std::size_t c = 0; c < 3; ++c) {
    const auto& cs = stats->per_class[c];
    INFO("class " << c << ": " << cs.radar_objects << " objects, " << cs.mean_points() << " points, "
                  << cs.mean_power_db() << " dB");
    REQUIRE(cs.radar_objects > 100);
    CHECK(cs.mean_points() == Approx(s.radar.mean_points[c]).epsilon(0.25));
    CHECK(cs.mean_power_db() == Approx(s.radar.mean_power_db[c]).epsilon(0.25));
  }
}

TEST_CASE("gt boxes agree with the projected 3D hulls of the targets", "[sim]") {
  Scenario s = small_scenario("lake_day_glare", 60, 3);
  s.camera.width_px = 960;
  s.camera.height_px = 540;
  auto rig = usvt::sim::SensorRig::make(s);
  REQUIRE(rig.has_value());
  usvt::sim::Rng rng(usvt::sim::mix_seed(s.seed, 1));
  const auto world = usvt::sim::World::build(s, rng);
  std::size_t checked = 0;
  for (std::uint32_t f = 1; f <= 60; f += 5) {
    const double t = (f - 1) / s.camera.fps;
    const auto view = usvt::sim::compute_frame_view(world, *rig, s, f, t);
    const auto ego = world.ego_at(t);
    const auto w_to_cam = rig->world_to_camera(ego.pose);
    for (const auto& tv : view.targets) {
      if (!tv.annotated || tv.in_frame_fraction < 1.0) continue;
      const auto& target = world.targets()[tv.target_index];
      const auto pose = world.target_pose(target, t);
      Eigen::Isometry3d body_to_w = Eigen::Isometry3d::Identity();
      body_to_w.linear() = pose.rotation();
      body_to_w.translation() = pose.position_m;
      // Independent projection of every hull vertex with the camera model.
      double l = 1e18, tp = 1e18, r = -1e18, b = -1e18;
      bool all_in_front = true;
      for (const auto& part : target.parts) {
        for (const auto& v : part.vertices) {
          const auto p = rig->camera().project_camera_point(w_to_cam * (body_to_w * v));
          all_in_front = all_in_front && !p.behind_camera;
          l = std::min(l, p.u_px);
          r = std::max(r, p.u_px);
          tp = std::min(tp, p.v_px);
          b = std::max(b, p.v_px);
        }
      }
      if (!all_in_front) continue;
      CHECK(tv.box.left == Approx(l).margin(0.5));
      CHECK(tv.box.right() == Approx(r).margin(0.5));
      CHECK(tv.box.top == Approx(tp).margin(0.5));
      CHECK(tv.box.bottom() == Approx(b).margin(0.5));
      // And the box lies within the projection of the hull's bounding box, overlapping it well.
      double bl = 1e18, bt = 1e18, br = -1e18, bb = -1e18;
      for (const auto& corner : target.box_corners()) {
        const auto p = rig->camera().project_camera_point(w_to_cam * (body_to_w * corner));
        bl = std::min(bl, p.u_px);
        br = std::max(br, p.u_px);
        bt = std::min(bt, p.v_px);
        bb = std::max(bb, p.v_px);
      }
      const usvt::BoxTlwh hull_box{bl, bt, br - bl, bb - bt};
      CHECK(tv.box.left >= bl - 0.5);
      CHECK(tv.box.right() <= br + 0.5);
      CHECK(iou(tv.box, hull_box) > 0.3);  // the box corners overshoot where there is no superstructure
      ++checked;
    }
  }
  CHECK(checked > 20);
}

TEST_CASE("noise-free radar returns lie on the deck outline the camera renders including the pointed bow",
          "[sim]") {
  Scenario s = small_scenario("lake_day_glare", 90, 4);
  s.radar.range_noise_m = 0.0;
  s.radar.angle_noise_deg = 0.0;
  s.radar.range_resolution_m = 1e-6;
  s.radar.angle_resolution_deg = 1e-6;
  s.radar.ghost_probability = 0.0;
  auto rig = usvt::sim::SensorRig::make(s);
  REQUIRE(rig.has_value());
  usvt::sim::Rng rng(usvt::sim::mix_seed(s.seed, 1));
  const auto world = usvt::sim::World::build(s, rng);
  const usvt::sim::RadarModel radar(s, world, *rig);
  usvt::sim::Rng scan_rng(7);
  std::size_t checked = 0, on_bow = 0;
  for (const auto& when : usvt::sim::radar_schedule(s)) {
    const std::vector<double> no_occlusion(world.targets().size(), 0.0);
    const auto scan = radar.scan(when, 0, no_occlusion, scan_rng);
    const Eigen::Isometry3d r_to_w = rig->world_to_radar(world.ego_at(when.t_s).pose).inverse();
    for (const auto& p : scan.points) {
      if (p.instance < 0) continue;
      const auto it = std::find_if(world.targets().begin(), world.targets().end(),
                                   [&](const auto& t) { return t.id == p.instance; });
      REQUIRE(it != world.targets().end());
      const auto pose = world.target_pose(*it, when.t_s);
      const Eigen::Vector3d body =
          pose.rotation().transpose() * (r_to_w * Eigen::Vector3d(p.x_m, p.y_m, p.z_m) - pose.position_m);
      // The hull part's top face, in the order of its vertices.
      const auto& v = it->parts.front().vertices;
      double deck = -1e18;
      for (const auto& q : v)
        deck = std::max(deck, q.z());
      std::vector<Eigen::Vector2d> outline;
      for (const auto& q : v)
        if (q.z() == deck) outline.emplace_back(q.x(), q.y());
      REQUIRE(outline.size() >= 3);
      double nearest_edge = 1e18;
      for (std::size_t i = 0; i < outline.size(); ++i) {
        const Eigen::Vector2d a = outline[i], b = outline[(i + 1) % outline.size()];
        const Eigen::Vector2d q(body.x(), body.y());
        const double along = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        nearest_edge = std::min(nearest_edge, (q - (a + along * (b - a))).norm());
      }
      CHECK(nearest_edge < 1e-3 * std::max(1.0, static_cast<double>(p.range_m)));
      double shoulder = -1e18;  // the bow edges start at the foremost corner off the centre line
      for (const auto& c : outline)
        if (std::abs(c.y()) > 1e-9) shoulder = std::max(shoulder, c.x());
      on_bow += body.x() > shoulder + 1e-3 ? 1U : 0U;
      ++checked;
    }
  }
  CHECK(checked > 500);
  CHECK(on_bow > 10);
}

TEST_CASE("visibility reflects occlusion, frame edges and darkness", "[sim]") {
  Scenario s = small_scenario("dock_night", 0, 9);
  s.duration_s = 20.0;
  const fs::path root = temp_dir("visibility");
  usvt::sim::GenerateOptions options;
  options.write_images = false;
  auto report = usvt::sim::generate_sequence(s, root.string(), options);
  REQUIRE(report.has_value());
  auto gt = usvt::dataset::read_gt((root / "images/train" / s.name / "gt/gt.txt").string(),
                                   usvt::dataset::ClassNumbering::kOneBased);
  REQUIRE(gt.has_value());
  std::size_t full = 0, partial = 0;
  for (const auto& row : gt->rows) {
    REQUIRE(row.visibility >= 0.0);
    REQUIRE(row.visibility <= 1.0);
    REQUIRE(row.box.left >= 0.0);
    REQUIRE(row.box.right() <= 320.0 + 1e-6);
    if (row.visibility > 0.99) ++full;
    if (row.visibility < 0.5) ++partial;
  }
  CHECK(full > 0);
  CHECK(partial > 0);  // occluded, cut by the frame edge, or unlit at night
}

TEST_CASE("encounters: look-alike pairs whose bearings meet at two ranges, moving apart across the water",
          "[sim]") {
  auto s = usvt::sim::preset("river_encounters");
  REQUIRE(s);
  s->seed = 3;
  const int background = s->targets.ships + s->targets.boats + s->targets.vessels + s->targets.moored;
  usvt::sim::Rng rng(7);
  const auto world = usvt::sim::World::build(*s, rng);
  const auto& targets = world.targets();
  REQUIRE(static_cast<int>(targets.size()) == background + 2 * s->targets.encounters);
  std::set<int> ids;
  for (const auto& t : targets)
    ids.insert(t.id);
  CHECK(ids.size() == targets.size());

  for (int k = 0; k < s->targets.encounters; ++k) {
    const auto& near = targets[static_cast<std::size_t>(background + 2 * k)];
    const auto& far = targets[static_cast<std::size_t>(background + 2 * k + 1)];
    INFO("encounter " << k);
    CHECK(near.object_class == usvt::ObjectClass::kBoat);
    CHECK(near.length_m == far.length_m);
    CHECK(near.width_m == far.width_m);
    CHECK(near.parts.size() == far.parts.size());
    // The closest the two bearings come, seen from the ego, and the ranges then.
    double best_diff = 1e9, near_range = 0.0, far_range = 0.0, best_t = 0.0;
    for (double t = 0.0; t < world.duration_s(); t += 0.1) {
      const auto ego = world.ego_at(t).pose.position_m;
      const auto a = world.target_at(near, t), b = world.target_at(far, t);
      const double bearing_a = std::atan2(a.y_m - ego.y(), a.x_m - ego.x());
      const double bearing_b = std::atan2(b.y_m - ego.y(), b.x_m - ego.x());
      if (std::abs(bearing_a - bearing_b) < best_diff) {
        best_diff = std::abs(bearing_a - bearing_b);
        near_range = std::hypot(a.x_m - ego.x(), a.y_m - ego.y());
        far_range = std::hypot(b.x_m - ego.x(), b.y_m - ego.y());
        best_t = t;
      }
    }
    CHECK(best_diff < 0.5 * usvt::geometry::kDegToRad);
    CHECK(near_range >= s->targets.encounter_near_m[0] - 2.0);
    CHECK(near_range <= s->targets.encounter_near_m[1] + 2.0);
    CHECK(far_range - near_range >= s->targets.encounter_gap_m[0] - 2.0);
    // Opposite lateral motion at the meeting: the boxes pass over each other.
    const auto a = world.target_at(near, best_t), b = world.target_at(far, best_t);
    CHECK(std::sin(a.heading_rad) * std::sin(b.heading_rad) < 0.0);
    CHECK(a.speed_mps > 0.0);
    CHECK(b.speed_mps > 0.0);
  }
}

TEST_CASE("a scenario without encounters draws its world as before (its own random stream)", "[sim]") {
  auto with = usvt::sim::preset("wide_river_day_clear");
  REQUIRE(with);
  auto without = *with;
  with->targets.encounters = 2;
  usvt::sim::Rng rng_a(11), rng_b(11);
  const auto a = usvt::sim::World::build(*with, rng_a);
  const auto b = usvt::sim::World::build(without, rng_b);
  REQUIRE(a.targets().size() == b.targets().size() + 4);
  for (std::size_t i = 0; i < b.targets().size(); ++i) {
    CHECK(a.targets()[i].id == b.targets()[i].id);
    CHECK(a.targets()[i].length_m == b.targets()[i].length_m);
    CHECK(a.targets()[i].track.back().x_m == b.targets()[i].track.back().x_m);
  }
}
