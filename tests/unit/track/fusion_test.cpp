// Radar-camera fusion (docs/fusion.md): coasting through a camera blackout, the range gate, the relaxed
// association under sway, and the helpers, for every tracker family.
#include <catch2/catch.hpp>

#include <functional>
#include <map>
#include <set>

#include "test_util.hpp"
#include "usvt/common/config.hpp"
#include "usvt/track/fusion.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

namespace {

constexpr double kRate = 30.0;

// A boat seen by the camera (box) and the radar (cluster), moving at constant image and range rates.
struct Boat {
  double x0 = 100.0, y = 300.0, w = 60.0, h = 30.0;
  double vx_px = 2.0;  // per frame
  double range0_m = 80.0;
  double range_rate_mps = 0.0;
  double vx_mps = 1.0, vy_mps = 0.0;
  [[nodiscard]] usvt::BoxTlwh box(std::uint32_t frame) const { return {x0 + vx_px * (frame - 1), y, w, h}; }
  [[nodiscard]] double range(std::uint32_t frame) const {
    return range0_m + range_rate_mps * (frame - 1) / kRate;
  }
};

usvt::RadarCluster cluster_of(const Boat& b, std::uint32_t frame, double shift_u = 0.0) {
  usvt::RadarCluster c;
  const usvt::BoxTlwh box = b.box(frame);
  // The points cover the lower part of the hull: the cluster's image box is smaller and lower.
  c.image_box = {box.left + 0.2 * box.width + shift_u, box.top + 0.4 * box.height, 0.6 * box.width,
                 0.5 * box.height};
  c.range_m = b.range(frame);
  c.centroid_x_m = c.range_m;
  c.velocity_x_mps = b.vx_mps;
  c.velocity_y_mps = b.vy_mps;
  c.velocity_cov = {0.05, 0.0, 0.05};
  c.point_count = 20;
  c.flags = usvt::kClusterVelocityValid | usvt::kClusterImageBoxValid;
  return c;
}

struct Scene {
  std::vector<Boat> boats;
  // Whether the camera detects boat b in frame f (default: always).
  std::function<bool(std::size_t, std::uint32_t)> camera = [](std::size_t, std::uint32_t) { return true; };
  // Image shift of everything in frame f (camera sway), applied to boxes and clusters alike.
  std::function<double(std::uint32_t)> sway = [](std::uint32_t) { return 0.0; };
  // Whether the radar sees boat b in frame f (default: always, at the radar's rate).
  std::function<bool(std::size_t, std::uint32_t)> radar = [](std::size_t, std::uint32_t) { return true; };
  // Image shift of boat b's cluster alone in frame f (its points from another part of the hull).
  std::function<double(std::size_t, std::uint32_t)> cluster_shift = [](std::size_t, std::uint32_t) {
    return 0.0;
  };
  // The range a boat's cluster reports (default: its own).
  std::function<double(std::size_t, std::uint32_t)> range;
  bool radar_every_frame = false;  // default: 15 Hz radar, 30 Hz camera
};

FrameInput scene_frame(const Scene& s, std::uint32_t f) {
  FrameInput in;
  in.frame = f;
  in.stamp_ns = 1'000'000'000LL + static_cast<std::int64_t>((f - 1) * 1e9 / kRate);
  in.radar_available = s.radar_every_frame || f % 2 == 1;
  for (std::size_t b = 0; b < s.boats.size(); ++b) {
    const double shift = s.sway(f);
    if (s.camera(b, f)) {
      usvt::BoxTlwh box = s.boats[b].box(f);
      box.left += shift;
      in.detections.push_back(det(box.left, box.top, box.width, box.height, 0.9));
    }
    if (in.radar_available && s.radar(b, f)) {
      usvt::RadarCluster c = cluster_of(s.boats[b], f, shift + s.cluster_shift(b, f));
      if (s.range) c.range_m = s.range(b, f);
      in.clusters.push_back(c);
    }
  }
  return in;
}

TrackerConfig fusion_config(TrackerKind kind, bool fusion) {
  TrackerConfig c = make_preset(kind, Preset::kUsvtrack);
  c.per_class = false;
  c.rcm.enabled = fusion;
  c.fusion.enabled = fusion;
  return c;
}

// Outputs per frame: id -> box.
using Outputs = std::map<std::uint32_t, std::map<std::uint64_t, usvt::BoxTlwh>>;

Outputs run(const Scene& s, const TrackerConfig& config, std::uint32_t frames) {
  auto tracker = make(config);
  Outputs out;
  for (std::uint32_t f = 1; f <= frames; ++f) {
    for (const usvt::TrackOutput& o : tracker->update(scene_frame(s, f)))
      out[f][o.id] = o.box;
  }
  return out;
}

// The id output nearest to `box` in frame f (0: none within half a box width).
std::uint64_t id_near(const Outputs& out, std::uint32_t f, const usvt::BoxTlwh& box) {
  const auto it = out.find(f);
  if (it == out.end()) return 0;
  std::uint64_t best = 0;
  double best_d = 0.5 * box.width;
  for (const auto& [id, b] : it->second) {
    const double d = std::hypot(b.center_x() - box.center_x(), b.center_y() - box.center_y());
    if (d <= best_d) {
      best_d = d;
      best = id;
    }
  }
  return best;
}

// Every tracker's own lost buffer (ByteTrack family) and maximum age (SORT family) at 1 s.
void one_second_buffers(TrackerConfig& config) {
  for (ByteTrackConfig* b : {&config.bytetrack, &config.botsort.base}) {
    b->track_buffer_frames = 30;
    b->track_buffer_s = 1.0;
  }
  for (OcSortConfig* o : {&config.ocsort, &config.hybridsort.base}) {
    o->max_age_frames = 30;
    o->max_age_s = 1.0;
  }
}

const TrackerKind kKinds[] = {TrackerKind::kByteTrack, TrackerKind::kOcSort, TrackerKind::kBotSort,
                              TrackerKind::kHybridSort};

}  // namespace

TEST_CASE("Fusion coasts a track through a 2 s camera blackout: same id, boxes output", "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  s.boats.push_back(Boat{});
  // Frames 31-90 (2 s): a droplet hides the boat from the camera; the radar still sees it.
  s.camera = [](std::size_t, std::uint32_t f) { return f < 31 || f > 90; };
  const Outputs fused = run(s, fusion_config(kind, true), 120);
  const std::uint64_t id = id_near(fused, 30, s.boats[0].box(30));
  REQUIRE(id != 0);
  for (std::uint32_t f = 31; f <= 90; ++f) {
    CAPTURE(f);
    const usvt::BoxTlwh truth = s.boats[0].box(f);
    REQUIRE(id_near(fused, f, truth) == id);
    const usvt::BoxTlwh& b = fused.at(f).at(id);
    CHECK(b.width == Approx(truth.width).epsilon(0.2));
    CHECK(std::abs(b.center_x() - truth.center_x()) < 0.25 * truth.width);
  }
  CHECK(id_near(fused, 120, s.boats[0].box(120)) == id);

  SECTION("camera-only outputs nothing during the blackout") {
    const Outputs camera = run(s, fusion_config(kind, false), 120);
    std::size_t output_frames = 0;
    for (std::uint32_t f = 31; f <= 90; ++f)
      output_frames += id_near(camera, f, s.boats[0].box(f)) != 0 ? 1U : 0U;
    CHECK(output_frames == 0);
  }
}

TEST_CASE("Fusion stops coasting after coast_max_s and without radar", "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  s.boats.push_back(Boat{});
  s.camera = [](std::size_t, std::uint32_t f) { return f <= 30; };
  TrackerConfig config = fusion_config(kind, true);
  config.fusion.coast_max_s = 1.0;
  const Outputs fused = run(s, config, 100);
  CHECK(id_near(fused, 55, s.boats[0].box(55)) != 0);  // 0.8 s after the camera's last box
  CHECK(id_near(fused, 70, s.boats[0].box(70)) == 0);  // past coast_max_s

  SECTION("the radar gone too: no box a scan period after the last cluster") {
    Scene dark = s;
    dark.boats[0].range0_m = 80.0;
    auto tracker = make(config);
    std::size_t late = 0;
    for (std::uint32_t f = 1; f <= 60; ++f) {
      FrameInput in = scene_frame(dark, f);
      if (f > 30) in.clusters.clear();  // radar loses it with the camera
      const auto out = tracker->update(in);
      if (f >= 34) late += out.size();
    }
    CHECK(late == 0);
  }
}

TEST_CASE("Fusion keeps a track on the radar without output past coast_max_s: the id survives a 4 s blackout",
          "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  s.boats.push_back(Boat{});
  s.camera = [](std::size_t, std::uint32_t f) { return f <= 30 || f > 150; };  // frames 31-150 hidden
  TrackerConfig config = fusion_config(kind, true);
  // The trackers' own buffers at 1 s (the preset's 100 frames bridge this constant-velocity gap by
  // themselves).
  one_second_buffers(config);
  REQUIRE(config.fusion.coast_max_s == Approx(2.0));
  REQUIRE(config.fusion.coast_hidden_max_s == Approx(5.0));
  const Outputs fused = run(s, config, 170);
  const std::uint64_t id = id_near(fused, 30, s.boats[0].box(30));
  REQUIRE(id != 0);
  CHECK(id_near(fused, 85, s.boats[0].box(85)) == id);  // coasting, output
  for (std::uint32_t f = 100; f <= 150; ++f) {
    CAPTURE(f);
    CHECK(fused.count(f) == 0);  // kept, not output
  }
  CHECK(id_near(fused, 170, s.boats[0].box(170)) == id);

  SECTION("without it the boat comes back with a new id") {
    TrackerConfig off = config;
    off.fusion.coast_hidden_max_s = 0.0;

    const Outputs other = run(s, off, 170);
    const std::uint64_t before = id_near(other, 30, s.boats[0].box(30));
    const std::uint64_t after = id_near(other, 170, s.boats[0].box(170));
    CHECK(after != 0);
    CHECK(after != before);
  }
}

TEST_CASE("Fusion keeps both ids when two boats cross at different ranges", "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  Boat near_boat;
  near_boat.x0 = 100.0;
  near_boat.vx_px = 4.0;
  near_boat.range0_m = 40.0;
  Boat far_boat = near_boat;
  far_boat.x0 = 500.0;
  far_boat.vx_px = -4.0;
  far_boat.y = 305.0;
  far_boat.range0_m = 120.0;
  far_boat.vx_mps = -1.0;
  s.boats = {near_boat, far_boat};
  // The far boat is hidden behind the near one while they overlap (frames 45-58).
  s.camera = [](std::size_t b, std::uint32_t f) { return b == 0 || f < 45 || f > 58; };
  const Outputs fused = run(s, fusion_config(kind, true), 100);
  const std::uint64_t near_id = id_near(fused, 30, near_boat.box(30));
  const std::uint64_t far_id = id_near(fused, 30, far_boat.box(30));
  REQUIRE(near_id != 0);
  REQUIRE(far_id != 0);
  REQUIRE(near_id != far_id);
  CHECK(id_near(fused, 100, near_boat.box(100)) == near_id);
  CHECK(id_near(fused, 100, far_boat.box(100)) == far_id);
}

TEST_CASE("Fusion with the range gate refuses a first-stage pair whose detection's cluster lies elsewhere",
          "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  s.boats.push_back(Boat{});
  // From frame 41 the boat at the track's place reports 160 m instead of 80 m: another object.
  s.range = [](std::size_t, std::uint32_t f) { return f <= 40 ? 80.0 : 160.0; };
  s.radar_every_frame = true;
  TrackerConfig gated = fusion_config(kind, true);
  gated.fusion.range_gate = true;  // off by default (docs/fusion.md)
  const Outputs camera = run(s, fusion_config(kind, false), 50);
  const Outputs fused = run(s, gated, 50);
  const std::uint64_t id = id_near(fused, 40, s.boats[0].box(40));
  REQUIRE(id != 0);
  // Camera-only: the same id goes on. Fusion: the pair is refused, the detection gets another id.
  CHECK(id_near(camera, 50, s.boats[0].box(50)) == id_near(camera, 40, s.boats[0].box(40)));
  // (The old track is held on its prediction for radar_gap_s, as through a radar miss, then dropped.)
  for (std::uint32_t f = 41 + 1 + static_cast<std::uint32_t>(fusion_steps(gated.fusion.radar_gap_s, kRate));
       f <= 50; ++f) {
    CAPTURE(f);
    CHECK(id_near(fused, f, s.boats[0].box(f)) != id);
  }
  CHECK(id_near(fused, 50, s.boats[0].box(50)) != 0);
}

TEST_CASE("Fusion re-finds a detection through its cluster after a sway jump beyond IoU", "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  s.boats.push_back(Boat{});
  // A wave slam: from frame 41 everything sits 70 px (more than a box width: IoU 0) to the right, 5 frames.
  s.sway = [](std::uint32_t f) { return f >= 41 && f <= 45 ? 70.0 : 0.0; };
  const Outputs fused = run(s, fusion_config(kind, true), 60);
  const Outputs camera = run(s, fusion_config(kind, false), 60);
  const std::uint64_t id = id_near(fused, 39, s.boats[0].box(39));
  REQUIRE(id != 0);
  usvt::BoxTlwh jumped = s.boats[0].box(41);
  jumped.left += 70.0;
  CHECK(id_near(fused, 41, jumped) == id);
  CHECK(id_near(fused, 60, s.boats[0].box(60)) == id);
  SECTION("camera-only gives the jumped box another id") {
    const std::uint64_t camera_id = id_near(camera, 39, s.boats[0].box(39));
    CHECK(id_near(camera, 42, jumped) != camera_id);
  }
}

TEST_CASE("A coasting track whose box drifted with its cluster re-finds the returning detection by IoU",
          "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  s.boats.push_back(Boat{});
  // Frames 31-60: the camera misses the boat; the radar's points come from its stern from then on, 45 px
  // (three quarters of a box width) to the side, so the coasted box drifts there and the detection that
  // returns at frame 61 overlaps it by IoU ~0.14 and has no radar evidence of its own.
  s.camera = [](std::size_t, std::uint32_t f) { return f < 31 || f > 60; };
  s.cluster_shift = [](std::size_t, std::uint32_t f) { return f >= 31 ? 45.0 : 0.0; };
  const TrackerConfig defaults = fusion_config(kind, true);
  REQUIRE(defaults.fusion.refind_min_iou == Approx(0.1));
  REQUIRE(defaults.fusion.coast_hold_iou == Approx(0.2));
  TrackerConfig config = defaults;
  config.fusion.coast_hold_iou = 0.0;  // the coast follows the cluster: what the re-find is for
  const Outputs fused = run(s, config, 80);
  const std::uint64_t id = id_near(fused, 30, s.boats[0].box(30));
  REQUIRE(id != 0);
  CHECK(id_near(fused, 50, s.boats[0].box(50)) == 0);  // coasting beside the boat
  CHECK(id_near(fused, 80, s.boats[0].box(80)) == id);

  SECTION("with the default coast hold the box stays on the boat's prediction instead") {
    // The stern cluster's box overlaps the prediction below IoU 0.2 once it jumped aside: held, not applied.
    const Outputs held = run(s, defaults, 80);
    const std::uint64_t held_id = id_near(held, 30, s.boats[0].box(30));
    REQUIRE(held_id != 0);
    CHECK(id_near(held, 50, s.boats[0].box(50)) == held_id);
    CHECK(id_near(held, 80, s.boats[0].box(80)) == held_id);
  }

  SECTION("without the re-find the returning boat gets a new id") {
    TrackerConfig off = config;
    off.fusion.refind_min_iou = 0.0;
    const Outputs other = run(s, off, 80);
    const std::uint64_t before = id_near(other, 30, s.boats[0].box(30));
    REQUIRE(before != 0);
    const std::uint64_t after = id_near(other, 80, s.boats[0].box(80));
    CHECK(after != 0);
    CHECK(after != before);
  }
}

TEST_CASE("Fusion matches clusters behind left-over detections before the others", "[track][fusion]") {
  Boat boat;
  const std::uint32_t f = 20;
  RadarAnchor anchor;
  FusionConfig fc;
  fc.coast_min_updates = 0;
  fc.position_gate = false;
  const FusionStep step{f, kRate, nullptr};
  usvt::RadarCluster own = cluster_of(boat, f - 1);
  anchor_observe_camera(anchor, boat.box(f - 1), &own, {f - 1, kRate, nullptr}, fc);
  // Two clusters: one right on the prediction without a detection (a second one of the hull, clutter) and
  // one 20 px off behind a detection the camera stages left over.
  const std::vector<usvt::RadarCluster> clusters{cluster_of(boat, f), cluster_of(boat, f, 20.0)};
  const std::vector<AnchorQuery> queries{{boat.box(f), &anchor, nullptr}};
  const std::vector<char> taken(2, 0);
  const std::vector<char> backing{0, 1};
  const RcmConfig rcm;
  CHECK(match_anchor_clusters_detections_first(queries, clusters, taken, backing, step, fc, rcm) ==
        std::vector<int>{1});
  fc.detections_first = false;
  CHECK(match_anchor_clusters_detections_first(queries, clusters, taken, backing, step, fc, rcm) ==
        std::vector<int>{0});
  SECTION("a query without a detection's cluster in its gates still coasts on the nearest other") {
    fc.detections_first = true;
    const std::vector<char> none(2, 0);
    CHECK(match_anchor_clusters_detections_first(queries, clusters, taken, none, step, fc, rcm) ==
          std::vector<int>{0});
  }
}

TEST_CASE("refind_coasting_pairs pairs by decreasing IoU, sizes compatible, each detection once",
          "[track][fusion]") {
  FusionConfig fc;
  fc.refind_min_iou = 0.1;
  const std::vector<usvt::BoxTlwh> tracks{{0, 0, 60, 30}, {40, 0, 60, 30}};
  // Detection 0 overlaps track 1 more than track 0; detection 1 is twice the size (refused); detection 2
  // overlaps track 0 by IoU 0.2.
  const std::vector<usvt::BoxTlwh> dets{{30, 0, 60, 30}, {0, 0, 130, 60}, {-40, 0, 60, 30}};
  CHECK(refind_coasting_pairs(tracks, dets, fc) == std::vector<int>{2, 0});
  fc.refind_min_iou = 0.0;
  CHECK(refind_coasting_pairs(tracks, dets, fc) == std::vector<int>{-1, -1});
}

TEST_CASE("coast_holds: a coast box overlapping the prediction below coast_hold_iou is held",
          "[track][fusion]") {
  FusionConfig fc;
  const usvt::BoxTlwh predicted{100, 100, 60, 30};
  const usvt::BoxTlwh near{110, 100, 60, 30};  // IoU 50 / 70 = 0.71
  const usvt::BoxTlwh far{100, 135, 60, 30};   // 35 px lower: no overlap
  fc.coast_hold_iou = 0.0;
  CHECK_FALSE(coast_holds(far, predicted, fc));  // 0: off
  fc.coast_hold_iou = 0.3;
  CHECK(coast_holds(far, predicted, fc));
  CHECK_FALSE(coast_holds(near, predicted, fc));
  fc.coast_hold_iou = 0.8;
  CHECK(coast_holds(near, predicted, fc));
  auto bad = usvt::config::ConfigReader::from_string(
      "track:\n  tracker: bytetrack\n  fusion:\n    coast_hold_iou: 1.5\n", "t.yaml");
  REQUIRE(bad);
  (void)load_tracker_config(*bad);
  const usvt::Status s = bad->finish();
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("key 'track.fusion.coast_hold_iou' must be in [0, 1]"));
}

TEST_CASE(
    "relaxed_offset_consistent: a relaxed pair's detection must sit at the track's offset from its cluster",
    "[track][fusion]") {
  FusionConfig fc;
  RadarAnchor anchor;
  usvt::RadarCluster cl;
  cl.image_box = {80, 100, 20, 10};  // centre (90, 105): a cluster that merged two hulls side by side
  const usvt::BoxTlwh predicted{100, 95, 40, 30};  // the track's boat, right of the cluster centre
  const usvt::BoxTlwh own{101, 96, 40, 30};        // its own detection
  const usvt::BoxTlwh neighbour{50, 100, 50, 20};  // the neighbour's detection, explained by the same cluster
  CHECK(relaxed_offset_consistent(neighbour, predicted, anchor, cl, fc));  // off by default
  fc.relaxed_offset_gate = 0.5;
  CHECK(relaxed_offset_consistent(neighbour, predicted, anchor, cl, fc));  // no offset learned yet
  anchor.offset_valid = true;
  anchor.offset_u_px = 30.0;  // box centre (120, 110) = cluster centre + (30, 5)
  anchor.offset_v_px = 5.0;
  CHECK(relaxed_offset_consistent(own, predicted, anchor, cl, fc));
  CHECK_FALSE(relaxed_offset_consistent(neighbour, predicted, anchor, cl, fc));  // 45 px left, gate 20 px
  auto bad = usvt::config::ConfigReader::from_string(
      "track:\n  tracker: bytetrack\n  fusion:\n    relaxed_offset_gate: -1\n", "t.yaml");
  REQUIRE(bad);
  (void)load_tracker_config(*bad);
  const usvt::Status s = bad->finish();
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("key 'track.fusion.relaxed_offset_gate' must be >= 0"));
}

TEST_CASE("Fusion refuses relaxed pairs through a cluster that also explained a neighbour's detection",
          "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  // Boat A (high score) and boat B just left of it (partly hidden: low score only), one radar cluster for
  // both hulls; boat C further right. From frame 31 the camera misses A; B's detection is still there.
  const usvt::BoxTlwh a{400, 300, 40, 30};
  const usvt::BoxTlwh b{372, 306, 50, 20};
  const usvt::BoxTlwh c{600, 300, 60, 30};
  auto frame = [&](std::uint32_t f) {
    FrameInput in;
    in.frame = f;
    in.stamp_ns = 1'000'000'000LL + static_cast<std::int64_t>((f - 1) * 1e9 / kRate);
    in.radar_available = true;
    if (f <= 30) in.detections.push_back(det(a.left, a.top, a.width, a.height, 0.9));
    in.detections.push_back(det(b.left, b.top, b.width, b.height, 0.35));
    in.detections.push_back(det(c.left, c.top, c.width, c.height, 0.9));
    // Once the camera misses A, the shared cluster's returns come mostly from B: its centre moves 15 px left.
    const double drift = f <= 30 ? 0.0 : -15.0;
    for (const usvt::BoxTlwh& image :
         {usvt::BoxTlwh{395 + drift, 313, 30, 10}, usvt::BoxTlwh{615, 315, 30, 12}}) {
      usvt::RadarCluster cl;
      cl.image_box = image;  // the first one's centre lies inside both A's and B's box
      cl.range_m = 80.0;
      cl.centroid_x_m = 80.0;
      cl.velocity_cov = {0.05, 0.0, 0.05};
      cl.point_count = 20;
      cl.flags = usvt::kClusterVelocityValid | usvt::kClusterImageBoxValid;
      in.clusters.push_back(cl);
    }
    return in;
  };
  auto run_with = [&](double shared_s, bool hold = true) {
    TrackerConfig config = fusion_config(kind, true);
    config.fusion.relaxed_shared_s = shared_s;
    config.fusion.shared_hold = hold;
    auto tracker = make(config);
    Outputs out;
    for (std::uint32_t f = 1; f <= 36; ++f)
      for (const usvt::TrackOutput& o : tracker->update(frame(f)))
        out[f][o.id] = o.box;
    return out;
  };
  const Outputs refused = run_with(2.0);
  const std::uint64_t id = id_near(refused, 30, a);
  REQUIRE(id != 0);
  for (std::uint32_t f = 31; f <= 36; ++f) {
    CAPTURE(f);
    REQUIRE(refused.at(f).count(id) == 1);
    CHECK(std::abs(refused.at(f).at(id).center_x() - a.center_x()) < 5.0);  // held where A is
  }
  SECTION("without the hold the coast follows the shared cluster off A") {
    const Outputs moved = run_with(2.0, false);
    const std::uint64_t moved_id = id_near(moved, 30, a);
    REQUIRE(moved.at(33).count(moved_id) == 1);
    CHECK(moved.at(33).at(moved_id).center_x() < a.center_x() - 10.0);
  }
  SECTION("without the rule the track takes B's detection") {
    const Outputs open = run_with(0.0);
    const std::uint64_t open_id = id_near(open, 30, a);
    REQUIRE(open.at(31).count(open_id) == 1);
    CHECK(std::abs(open.at(31).at(open_id).center_x() - b.center_x()) < 5.0);
  }
}

TEST_CASE(
    "relaxed_unshared, coast_shared_held: for relaxed_shared_s after an update through a shared cluster",
    "[track][fusion]") {
  FusionConfig fc;
  RadarAnchor anchor;
  const FusionStep at{100, 30.0, nullptr};
  anchor.shared_frame = 85;
  CHECK_FALSE(relaxed_unshared(anchor, at, fc));  // 0.5 s by default: 15 steps
  CHECK(coast_shared_held(anchor, at, fc));
  anchor.shared_frame = 84;
  CHECK(relaxed_unshared(anchor, at, fc));
  CHECK_FALSE(coast_shared_held(anchor, at, fc));
  anchor.shared_frame = 90;
  fc.shared_hold = false;
  CHECK_FALSE(coast_shared_held(anchor, at, fc));
  fc.shared_hold = true;
  fc.relaxed_shared_s = 0.0;
  CHECK(relaxed_unshared(anchor, at, fc));  // off
  CHECK_FALSE(coast_shared_held(anchor, at, fc));
  fc.relaxed_shared_s = 0.5;
  CHECK_FALSE(relaxed_unshared(anchor, at, fc));
  anchor.shared_frame = 85;
  CHECK_FALSE(relaxed_unshared(anchor, at, fc));
  anchor.shared_frame = 84;
  CHECK(relaxed_unshared(anchor, at, fc));
  anchor.shared_frame = 0;  // never shared
  CHECK(relaxed_unshared(anchor, at, fc));
  auto bad = usvt::config::ConfigReader::from_string(
      "track:\n  tracker: bytetrack\n  fusion:\n    relaxed_shared_s: -1\n", "t.yaml");
  REQUIRE(bad);
  (void)load_tracker_config(*bad);
  const usvt::Status s = bad->finish();
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("key 'track.fusion.relaxed_shared_s' must be >= 0"));
}

TEST_CASE("Fusion without radar input gives the camera-only tracks", "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  Scene s;
  s.boats.push_back(Boat{});
  s.camera = [](std::size_t, std::uint32_t f) { return f % 7 != 0; };
  auto a = make(fusion_config(kind, true));
  auto b = make(fusion_config(kind, false));
  for (std::uint32_t f = 1; f <= 80; ++f) {
    FrameInput in = scene_frame(s, f);
    in.radar_available = false;
    in.clusters.clear();
    const auto oa = a->update(in);
    const auto ob = b->update(in);
    REQUIRE(oa.size() == ob.size());
    for (std::size_t k = 0; k < oa.size(); ++k) {
      CHECK(oa[k].id == ob[k].id);
      CHECK(oa[k].box.left == ob[k].box.left);
    }
  }
}

TEST_CASE("Fusion state survives snapshot and restore mid-coast", "[track][fusion][snapshot]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  s.boats.push_back(Boat{});
  s.camera = [](std::size_t, std::uint32_t f) { return f < 31 || f > 60; };
  const TrackerConfig config = fusion_config(kind, true);
  auto whole = make(config);
  auto first = make(config);
  for (std::uint32_t f = 1; f <= 45; ++f) {
    (void)whole->update(scene_frame(s, f));
    (void)first->update(scene_frame(s, f));
  }
  auto second = make(config);
  REQUIRE(second->restore(first->snapshot()).is_ok());
  for (std::uint32_t f = 46; f <= 80; ++f) {
    const auto a = whole->update(scene_frame(s, f));
    const auto b = second->update(scene_frame(s, f));
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      CHECK(a[k].id == b[k].id);
      CHECK(a[k].box.left == b[k].box.left);
    }
  }
  CHECK(whole->stats().fusion_coast_frames > 0);
}

TEST_CASE("Anchor helpers: range gate, coasting window, cluster matching", "[track][fusion]") {
  FusionConfig fc;
  fc.coast_min_updates = 0;  // one camera update below
  RcmConfig rc;
  RadarAnchor a;
  usvt::RadarCluster cl = cluster_of(Boat{}, 1);
  anchor_observe_camera(a, Boat{}.box(1), &cl, {1, kRate, nullptr}, fc);
  REQUIRE(a.valid);
  CHECK(a.offset_valid);
  SECTION("range gate") {
    CHECK(anchor_range_consistent(a, 82.0, 2, kRate, fc));
    CHECK_FALSE(anchor_range_consistent(a, 100.0, 2, kRate, fc));
  }
  SECTION("coasting window and the hold between scans") {
    CHECK(anchor_may_coast(a, 1 + 150, kRate, fc));  // coast_hidden_max_s 5 s
    CHECK_FALSE(anchor_may_coast(a, 1 + 151, kRate, fc));
    CHECK_FALSE(anchor_hidden(a, 1 + 60, kRate, fc));  // output for coast_max_s 2 s
    CHECK(anchor_hidden(a, 1 + 61, kRate, fc));
    fc.coast_hidden_max_s = 0.0;
    CHECK(anchor_may_coast(a, 1 + 60, kRate, fc));
    CHECK_FALSE(anchor_may_coast(a, 1 + 61, kRate, fc));
    CHECK(anchor_may_hold(a, 4, kRate, fc));
    CHECK_FALSE(anchor_may_hold(a, 5, kRate, fc));
  }
  SECTION("the consistent cluster is matched, a taken or far one is not") {
    fc.image_gate = 1.0;
    const usvt::BoxTlwh predicted = Boat{}.box(3);
    std::vector<usvt::RadarCluster> clusters{cluster_of(Boat{}, 3), cluster_of(Boat{}, 3)};
    clusters[1].range_m = 150.0;
    std::vector<AnchorQuery> q{{predicted, &a, nullptr}};
    CHECK(match_anchor_clusters(q, clusters, {}, {3, kRate, nullptr}, fc, rc) == std::vector<int>{0});
    CHECK(match_anchor_clusters(q, clusters, {1, 0}, {3, kRate, nullptr}, fc, rc) == std::vector<int>{-1});
  }
  SECTION("the coast box sits where the cluster puts it, sized by the range ratio") {
    Boat closer;
    closer.range0_m = 40.0;
    usvt::RadarCluster near_cluster = cluster_of(Boat{}, 1);
    near_cluster.range_m = 40.0;
    const usvt::BoxTlwh b = anchor_coast_box(a, near_cluster, Boat{}.box(1));
    CHECK(b.width == Approx(120.0));
    CHECK(b.center_x() == Approx(Boat{}.box(1).center_x()));
  }
}

TEST_CASE("Fusion tracks carry their world-frame state when the frames carry the ego pose",
          "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  Boat boat;
  boat.range_rate_mps = 2.0;  // moving away at 2 m/s, straight ahead
  s.boats.push_back(boat);
  auto tracker = make(fusion_config(kind, true));
  usvt::TrackWorld last;
  for (std::uint32_t f = 1; f <= 90; ++f) {
    FrameInput in = scene_frame(s, f);
    in.ego.position_valid = in.ego.attitude_valid = true;
    in.ego.yaw_deg = 90.0;  // heading east, at rest at the ENU origin
    in.ego.origin_valid = true;
    in.ego.origin_latitude_deg = 30.5;
    in.ego.origin_longitude_deg = 114.3;
    for (const usvt::TrackOutput& o : tracker->update(in))
      if (f == 90) last = o.world;
  }
  REQUIRE(last.valid);
  CHECK(last.east_m == Approx(boat.range(90)).margin(1.0));
  CHECK(last.north_m == Approx(0.0).margin(1.0));
  CHECK(last.speed_mps == Approx(2.0).margin(0.4));
  CHECK(last.course_deg == Approx(90.0).margin(10.0));
  CHECK(last.geodetic_valid);
  SECTION("without the pose there is no world state") {
    auto plain = make(fusion_config(kind, true));
    for (std::uint32_t f = 1; f <= 30; ++f)
      for (const usvt::TrackOutput& o : plain->update(scene_frame(s, f)))
        CHECK_FALSE(o.world.valid);
  }
}

TEST_CASE("Fusion's position gate refuses to coast on another object's cluster", "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  // Boat 0 at 80 m dead ahead; during its camera blackout (frames 31-90) the radar loses it too and sees
  // only another object at the same range and in the same image place (bank clutter behind the hull), but
  // 20 m to the side.
  Scene s;
  s.boats.push_back(Boat{});
  s.boats.push_back(Boat{});
  s.camera = [](std::size_t b, std::uint32_t f) { return b == 0 && (f < 31 || f > 90); };
  s.radar = [](std::size_t b, std::uint32_t f) { return (b == 0) == (f < 31 || f > 90); };
  const auto coast_frames = [&](bool gate) {
    TrackerConfig c = fusion_config(kind, true);
    c.fusion.position_gate = gate;
    c.fusion.coast_min_updates = gate ? 2 : 0;  // without either, nothing checks where the cluster is
    auto tracker = make(c);
    for (std::uint32_t f = 1; f <= 90; ++f) {
      FrameInput in = scene_frame(s, f);
      if (f >= 31)
        for (usvt::RadarCluster& cl : in.clusters) {
          cl.centroid_y_m = 20.0;
          cl.centroid_x_m = std::sqrt(cl.range_m * cl.range_m - 400.0);
        }
      tracker->update(in);
    }
    return tracker->stats().fusion_coast_frames;
  };
  CHECK(coast_frames(false) >= 30);  // without the gate it follows the other object's cluster
  CHECK(coast_frames(true) <= 6);    // with it: held for radar_gap_s, then let go
}

namespace {

// The frame with an ego pose at rest at the ENU origin, heading east (the world state runs in ENU).
FrameInput with_pose(FrameInput in) {
  in.ego.position_valid = in.ego.attitude_valid = true;
  in.ego.yaw_deg = 90.0;
  return in;
}

Outputs run_with_pose(const Scene& s, const TrackerConfig& config, std::uint32_t frames) {
  auto tracker = make(config);
  Outputs out;
  for (std::uint32_t f = 1; f <= frames; ++f)
    for (const usvt::TrackOutput& o : tracker->update(with_pose(scene_frame(s, f))))
      out[f][o.id] = o.box;
  return out;
}

}  // namespace

TEST_CASE("Fusion revives a lost track where the radar last had it after the camera turned away",
          "[track][fusion]") {
  const TrackerKind kind = GENERATE(from_range(std::begin(kKinds), std::end(kKinds)));
  CAPTURE(to_string(kind));
  Scene s;
  Boat boat;
  boat.vx_px = 0.0;  // at rest
  s.boats.push_back(boat);
  // Frames 31-120: neither sensor sees the boat (behind a pier); meanwhile the camera turned, so from frame
  // 121 its box is 300 px to the side of where the tracker predicts it. The radar puts it where it was.
  s.camera = [](std::size_t, std::uint32_t f) { return f <= 30 || f > 120; };
  s.radar = [](std::size_t, std::uint32_t f) { return f <= 30 || f > 120; };
  s.sway = [](std::uint32_t f) { return f > 120 ? 300.0 : 0.0; };
  TrackerConfig config = fusion_config(kind, true);
  // The trackers' own buffers at 1 s: the lost track would be gone when the boat is back.
  one_second_buffers(config);
  config.fusion.revive_max_s = 5.0;
  usvt::BoxTlwh back = s.boats[0].box(140);
  back.left += 300.0;
  const Outputs revived = run_with_pose(s, config, 140);
  const std::uint64_t id = id_near(revived, 30, s.boats[0].box(30));
  REQUIRE(id != 0);
  CHECK(id_near(revived, 140, back) == id);

  SECTION("off, or longer than revive_max_s, the boat comes back with a new id") {
    TrackerConfig off = config;
    off.fusion.revive_max_s = GENERATE(0.0, 2.5);
    CAPTURE(off.fusion.revive_max_s);
    const Outputs other = run_with_pose(s, off, 140);
    const std::uint64_t after = id_near(other, 140, back);
    CHECK(after != 0);
    CHECK(after != id_near(other, 30, s.boats[0].box(30)));
  }
  SECTION("without the ego pose (no world frame) there is no revival") {
    const Outputs plain = run(s, config, 140);
    const std::uint64_t after = id_near(plain, 140, back);
    CHECK(after != 0);
    CHECK(after != id_near(plain, 30, s.boats[0].box(30)));
  }
}

TEST_CASE("revive_lost_pairs: inside the gate, one track's alone, of a compatible size, recent enough",
          "[track][fusion]") {
  FusionConfig fc;
  fc.revive_max_s = 5.0;
  FrameGeometry enu;
  enu.frame = StateFrame::kEnu;
  // A lost track whose clusters sat 80 m ahead (the geometry's identity rotation: radar frame = filter
  // frame), last seen at step 10 with a 60 x 30 px box at 80 m.
  Boat boat;
  RadarAnchor a;
  for (std::uint32_t f = 1; f <= 10; ++f) {
    const usvt::RadarCluster cl = cluster_of(boat, f);
    anchor_observe_camera(a, boat.box(f), &cl, {f, kRate, &enu}, fc);
  }
  REQUIRE(a.world.updates >= 2);
  const FusionStep step{40, kRate, &enu};  // 1 s later
  usvt::RadarCluster here = cluster_of(boat, 40);
  usvt::RadarCluster far = here;
  far.centroid_y_m += 30.0;  // 30 m to the side: outside the gate
  const usvt::BoxTlwh box{900.0, 500.0, 60.0, 30.0};
  const usvt::BoxTlwh huge{900.0, 500.0, 200.0, 100.0};
  const std::vector<ReviveQuery> one{{&a}};
  CHECK(revive_lost_pairs(one, {{box, &far}, {box, &here}}, step, fc) == std::vector<int>{1});
  CHECK(revive_lost_pairs(one, {{huge, &here}}, step, fc) == std::vector<int>{-1});
  CHECK(revive_lost_pairs(one, {{box, nullptr}}, step, fc) == std::vector<int>{-1});
  SECTION("a cluster inside two lost tracks' gates revives neither") {
    const RadarAnchor twin = a;
    const std::vector<ReviveQuery> two{{&a}, {&twin}};
    CHECK(revive_lost_pairs(two, {{box, &here}}, step, fc) == std::vector<int>{-1, -1});
  }
  SECTION("too old, off, or not in ENU") {
    const FusionStep late{10 + 6 * 30, kRate, &enu};
    CHECK(revive_lost_pairs(one, {{box, &here}}, late, fc) == std::vector<int>{-1});
    CHECK_FALSE(anchor_revivable(a, late, fc));
    CHECK(anchor_revivable(a, step, fc));
    FusionConfig off = fc;
    off.revive_max_s = 0.0;
    CHECK(revive_lost_pairs(one, {{box, &here}}, step, off) == std::vector<int>{-1});
    CHECK(revive_lost_pairs(one, {{box, &here}}, {40, kRate, nullptr}, fc) == std::vector<int>{-1});
  }
}

TEST_CASE("The revival keys load from YAML and refuse negative values", "[track][fusion][config]") {
  auto reader = usvt::config::ConfigReader::from_string(
      "track:\n  tracker: bytetrack\n  fusion:\n    revive_max_s: 7.5\n    revive_gate_chi2: 4.0\n");
  REQUIRE(reader);
  const TrackerConfig c = load_tracker_config(*reader);
  REQUIRE(reader->finish().is_ok());
  CHECK(c.fusion.revive_max_s == Approx(7.5));
  CHECK(c.fusion.revive_gate_chi2 == Approx(4.0));
  auto bad = usvt::config::ConfigReader::from_string(
      "track:\n  tracker: bytetrack\n  fusion:\n    revive_max_s: -1\n", "t.yaml");
  REQUIRE(bad);
  (void)load_tracker_config(*bad);
  const usvt::Status s = bad->finish();
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("t.yaml:4: key 'track.fusion.revive_max_s' must be >= 0"));
}

TEST_CASE("The height gate refuses a cluster at the track's place but at a bridge deck's height",
          "[track][fusion]") {
  Boat boat;
  const std::uint32_t f = 20;
  FusionConfig fc;
  fc.coast_min_updates = 0;
  fc.position_gate = false;
  fc.height_gate_m = 2.0;
  RadarAnchor anchor;
  usvt::RadarCluster own = cluster_of(boat, f - 1);
  own.centroid_z_m = 1.0;  // the hull
  anchor_observe_camera(anchor, boat.box(f - 1), &own, {f - 1, kRate, nullptr}, fc);
  REQUIRE(anchor.height_valid);
  usvt::RadarCluster deck = cluster_of(boat, f);
  deck.centroid_z_m = 6.0;  // the deck edge right above the boat
  usvt::RadarCluster hull = cluster_of(boat, f);
  hull.centroid_z_m = 1.5;
  const std::vector<AnchorQuery> queries{{boat.box(f), &anchor, nullptr}};
  const std::vector<char> taken(1, 0);
  const RcmConfig rcm;
  const FusionStep step{f, kRate, nullptr};
  CHECK(match_anchor_clusters(queries, {deck}, taken, step, fc, rcm) == std::vector<int>{-1});
  CHECK(match_anchor_clusters(queries, {hull}, taken, step, fc, rcm) == std::vector<int>{0});
  SECTION("the gate widens with range (elevation accuracy): 3 % of 200 m is 6 m") {
    usvt::RadarCluster far_deck = deck;
    far_deck.range_m = 200.0;
    CHECK(anchor_height_consistent(anchor, far_deck, fc));
  }
  SECTION("off, the deck is taken") {
    fc.height_gate_m = 0.0;
    CHECK(match_anchor_clusters(queries, {deck}, taken, step, fc, rcm) == std::vector<int>{0});
  }
}
