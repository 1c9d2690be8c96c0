// Pairing of camera frames with radar scans: synthetic timelines with jitter, drops and offsets; lockstep
// versus live decisions; duplicate, out-of-order and jumping stamps; missing streams.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <map>
#include <random>
#include <vector>

#include "sync_test_util.hpp"
#include "usvt/sync/synchronizer.hpp"

namespace usvt::sync {
namespace {

using test::kMs;

struct Timeline {
  std::vector<CameraFrameMeta> camera;
  std::vector<RadarScan> radar;  // radar clock
};

// Camera at 30 Hz, radar at 15 Hz with uniform jitter, dropped scans and a constant clock offset (radar clock
// = camera clock - offset).
Timeline make_timeline(std::uint32_t seed, int frames, std::int64_t offset_ns, double drop_probability,
                       std::int64_t jitter_ns) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int64_t> jitter(-jitter_ns, jitter_ns);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Timeline t;
  const std::int64_t t0 = 1'000'000'000'000;
  for (int i = 0; i < frames; ++i) {
    t.camera.push_back(
        test::camera_frame(static_cast<std::uint32_t>(i + 1), t0 + std::int64_t{i} * 33'333'333));
  }
  for (int k = 0; k < frames / 2 + 2; ++k) {
    if (unit(rng) < drop_probability) continue;
    const std::int64_t camera_clock = t0 + std::int64_t{k} * 66'666'667 + jitter(rng);
    t.radar.push_back(test::radar_scan(static_cast<std::uint32_t>(100 + k), camera_clock - offset_ns));
  }
  return t;
}

// Brute force: the scan nearest on the camera clock within tolerance, the earlier one on a tie; 0 = none.
std::map<std::uint32_t, std::uint32_t> expected_pairs(const Timeline& t, std::int64_t offset_ns,
                                                      std::int64_t tolerance_ns) {
  std::map<std::uint32_t, std::uint32_t> pairs;
  for (const auto& cam : t.camera) {
    std::uint32_t best = 0;
    std::int64_t best_stamp = 0;
    std::int64_t best_distance = tolerance_ns + 1;
    for (const auto& scan : t.radar) {
      const std::int64_t d = std::llabs(scan.stamp_ns + offset_ns - cam.stamp_ns);
      if (d < best_distance || (d == best_distance && best != 0 && scan.stamp_ns < best_stamp)) {
        best = scan.frame;
        best_distance = d;
        best_stamp = scan.stamp_ns;
      }
    }
    pairs[cam.frame] = best_distance <= tolerance_ns ? best : 0;
  }
  return pairs;
}

SyncConfig pairing_config(std::int64_t offset_ns) {
  SyncConfig c;
  c.use_calibration_time_offset = false;
  c.radar_time_offset_ns = offset_ns;
  return c;
}

std::map<std::uint32_t, std::uint32_t> pairs_of(const std::vector<SyncedFrame>& frames) {
  std::map<std::uint32_t, std::uint32_t> pairs;
  for (const auto& f : frames)
    pairs[f.frame] = (f.flags & kSyncRadarLess) != 0 ? 0 : f.radar_frame;
  return pairs;
}

// Feeds camera and radar in a merge order chosen by `radar_first_probability`, polling in lockstep after
// every push; each stream stays in its own order.
std::vector<SyncedFrame> run_lockstep(const Timeline& t, const SyncConfig& config, std::uint32_t merge_seed,
                                      double radar_first_probability) {
  Synchronizer sync(config);
  sync.set_expected_streams(true, false, false);
  std::mt19937 rng(merge_seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SyncedFrame> out;
  std::size_t c = 0, r = 0;
  auto collect = [&] {
    auto frames = sync.poll(0, true);
    out.insert(out.end(), frames.begin(), frames.end());
  };
  while (c < t.camera.size() || r < t.radar.size()) {
    const bool take_radar =
        c == t.camera.size() || (r < t.radar.size() && unit(rng) < radar_first_probability);
    if (take_radar) {
      sync.push_radar(t.radar[r++]);
    } else {
      sync.push_camera(t.camera[c++]);
    }
    collect();
  }
  sync.mark_end_of_stream(Stream::kRadar);
  collect();
  return out;
}

TEST_CASE("lockstep pairing equals the brute-force nearest scan for any interleaving", "[sync][pairing]") {
  const std::int64_t offset = GENERATE(as<std::int64_t>{}, 0, 12 * kMs, -20 * kMs);
  const Timeline t = make_timeline(7, 300, offset, 0.1, 5 * kMs);
  SyncConfig config = pairing_config(offset);
  config.max_radar_scans = 1000;  // radar may run the whole sequence ahead: exactness needs room to buffer
  const auto expected = expected_pairs(t, offset, config.tolerance_ns);

  const auto a = run_lockstep(t, config, 1, 0.5);
  const auto b = run_lockstep(t, config, 2, 0.05);  // camera far ahead of radar
  const auto c = run_lockstep(t, config, 3, 0.95);  // radar far ahead of camera
  REQUIRE(a.size() == t.camera.size());
  CHECK(pairs_of(a) == expected);
  CHECK(pairs_of(b) == expected);
  CHECK(pairs_of(c) == expected);
  // Some frames are radar-less because of the drops, and those are still released.
  const auto radar_less =
      std::count_if(expected.begin(), expected.end(), [](const auto& kv) { return kv.second == 0; });
  CHECK(radar_less > 0);
  CHECK(radar_less < 100);
}

TEST_CASE("the paired scan's stamps and offset are reported on the camera clock", "[sync][pairing]") {
  const std::int64_t offset = 12 * kMs;
  Synchronizer sync(pairing_config(offset));
  sync.set_expected_streams(true, false, false);
  sync.push_camera(test::camera_frame(1, 1000 * kMs));
  sync.push_radar(test::radar_scan(5, 1000 * kMs - offset + 3 * kMs));
  CHECK(sync.poll(0, true).empty());  // a closer scan could still come
  sync.push_radar(test::radar_scan(6, 1000 * kMs - offset + 70 * kMs));
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].radar_frame == 5);
  CHECK(frames[0].radar_stamp_ns == 1003 * kMs);
  CHECK(frames[0].time_offset_ns == -3 * kMs);
  CHECK((frames[0].flags & kSyncRadarLess) == 0);
  CHECK(frames[0].points.size() == 1);
}

TEST_CASE("a scan exactly at the tolerance pairs, one beyond it does not", "[sync][pairing]") {
  SyncConfig config = pairing_config(0);
  config.tolerance_ns = 10 * kMs;
  Synchronizer sync(config);
  sync.set_expected_streams(true, false, false);
  sync.push_camera(test::camera_frame(1, 100 * kMs));
  sync.push_camera(test::camera_frame(2, 200 * kMs));
  sync.push_radar(test::radar_scan(1, 110 * kMs));                 // exactly +tolerance from frame 1
  sync.push_radar(test::radar_scan(2, 200 * kMs + 10 * kMs + 1));  // 1 ns beyond for frame 2
  sync.mark_end_of_stream(Stream::kRadar);
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].radar_frame == 1);
  CHECK((frames[1].flags & kSyncRadarLess) != 0);
  CHECK(frames[1].radar_frame == 0);
  CHECK(sync.counters().radar_less == 1);
}

TEST_CASE("equidistant scans pair with the earlier one", "[sync][pairing]") {
  Synchronizer sync(pairing_config(0));
  sync.set_expected_streams(true, false, false);
  sync.push_radar(test::radar_scan(2, 110 * kMs));
  sync.push_radar(test::radar_scan(1, 90 * kMs));  // out of order, still useful
  sync.push_camera(test::camera_frame(1, 100 * kMs));
  sync.mark_end_of_stream(Stream::kRadar);
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].radar_frame == 1);
  CHECK(sync.counters().stream(Stream::kRadar).out_of_order == 1);
}

TEST_CASE("lockstep waits for the radar however long, live releases at the deadline",
          "[sync][lockstep][live]") {
  SyncConfig config = pairing_config(0);
  config.live_max_wait_ns = 500 * kMs;
  Synchronizer lockstep(config), live(config);
  for (Synchronizer* s : {&lockstep, &live}) {
    s->set_expected_streams(true, false, false);
    s->push_camera(test::camera_frame(1, 1000 * kMs));
    s->push_radar(test::radar_scan(1, 1010 * kMs));
  }
  CHECK(lockstep.poll(5000 * kMs, true).empty());  // time means nothing in lockstep
  CHECK(live.poll(1499 * kMs, false).empty());     // before the deadline
  const auto late = live.poll(1500 * kMs, false);
  REQUIRE(late.size() == 1);
  CHECK(late[0].radar_frame == 1);  // best so far
  CHECK((late[0].flags & kSyncLateRadar) != 0);
  CHECK(live.counters().late_radar == 1);
  CHECK(live.counters().live_timeouts == 1);

  SECTION("a scan beyond the tolerance makes both decide at once, without the late flag") {
    lockstep.push_radar(test::radar_scan(2, 1040 * kMs));
    const auto frames = lockstep.poll(0, true);
    REQUIRE(frames.size() == 1);
    CHECK(frames[0].radar_frame == 1);
    CHECK((frames[0].flags & kSyncLateRadar) == 0);
  }
}

TEST_CASE("live causal pairing releases a frame with a scan in tolerance at once, nearest waits",
          "[sync][live]") {
  SyncConfig config = pairing_config(0);
  config.live_max_wait_ns = 500 * kMs;
  Synchronizer nearest(config);
  config.live_causal_radar = true;
  Synchronizer causal(config);
  for (Synchronizer* s : {&nearest, &causal}) {
    s->set_expected_streams(true, false, false);
    s->push_radar(test::radar_scan(1, 990 * kMs));  // 10 ms before the frame, within tolerance
    s->push_camera(test::camera_frame(1, 1000 * kMs));
    s->push_camera(test::camera_frame(2, 1100 * kMs));  // no scan within tolerance yet
  }
  CHECK(nearest.poll(1001 * kMs, false).empty());  // a nearer scan could still come
  const auto now = causal.poll(1001 * kMs, false);
  REQUIRE(now.size() == 1);
  CHECK(now[0].frame == 1);
  CHECK(now[0].radar_frame == 1);
  CHECK((now[0].flags & kSyncLateRadar) == 0);
  CHECK(causal.counters().live_timeouts == 0);
  // Frame 2 has nothing within tolerance: causal pairing waits for one, then goes at once with it.
  CHECK(causal.poll(1101 * kMs, false).empty());
  causal.push_radar(test::radar_scan(2, 1120 * kMs));
  const auto second = causal.poll(1121 * kMs, false);
  REQUIRE(second.size() == 1);
  CHECK(second[0].radar_frame == 2);
}

TEST_CASE("live mode measures the wait from receive_ns when given", "[sync][live]") {
  Synchronizer sync(pairing_config(0));
  sync.set_expected_streams(true, false, false);
  CameraFrameMeta m = test::camera_frame(1, 10 * kMs);  // sensor clock far from the host clock
  m.receive_ns = 900'000 * kMs;
  sync.push_camera(m);
  CHECK(sync.poll(900'000 * kMs + 499 * kMs, false).empty());
  const auto frames = sync.poll(900'000 * kMs + 500 * kMs, false);
  REQUIRE(frames.size() == 1);
  CHECK((frames[0].flags & (kSyncRadarLess | kSyncLateRadar)) == (kSyncRadarLess | kSyncLateRadar));
}

TEST_CASE("missing streams: an absent radar never holds frames, an ended one releases them",
          "[sync][missing]") {
  SECTION("radar not expected") {
    Synchronizer sync(pairing_config(0));
    sync.set_expected_streams(false, false, false);
    sync.push_camera(test::camera_frame(1, 100 * kMs));
    sync.push_camera(test::camera_frame(2, 133 * kMs));
    const auto frames = sync.poll(0, true);
    REQUIRE(frames.size() == 2);
    CHECK((frames[0].flags & kSyncRadarLess) != 0);
    CHECK((frames[1].flags & kSyncRadarLess) != 0);
    CHECK((frames[0].flags & kSyncNoPose) != 0);
  }
  SECTION("radar ends mid-sequence") {
    Synchronizer sync(pairing_config(0));
    sync.set_expected_streams(true, false, false);
    sync.push_radar(test::radar_scan(1, 100 * kMs));
    sync.push_camera(test::camera_frame(1, 100 * kMs));
    sync.push_camera(test::camera_frame(2, 133 * kMs));
    sync.push_camera(test::camera_frame(3, 166 * kMs));
    CHECK(sync.poll(0, true).empty());
    sync.mark_end_of_stream(Stream::kRadar);
    const auto frames = sync.poll(0, true);
    REQUIRE(frames.size() == 3);
    CHECK(frames[0].radar_frame == 1);
    CHECK(frames[1].radar_frame == 1);  // 33 ms away, within the default 33.3 ms
    CHECK((frames[2].flags & kSyncRadarLess) != 0);
  }
  SECTION("expected GPS holds a lockstep frame until a fix at or after it") {
    Synchronizer sync(pairing_config(0));
    sync.set_expected_streams(false, true, false);
    sync.push_gps(test::gps_fix(90 * kMs, 30.0, 120.0));
    sync.push_camera(test::camera_frame(1, 100 * kMs));
    CHECK(sync.poll(0, true).empty());
    sync.push_gps(test::gps_fix(190 * kMs, 30.0, 120.0));
    const auto frames = sync.poll(0, true);
    REQUIRE(frames.size() == 1);
    CHECK(frames[0].ego.position_valid);
    CHECK((frames[0].flags & kSyncPoseExtrapolated) == 0);
  }
}

TEST_CASE("duplicate stamps are dropped and counted", "[sync][hygiene]") {
  Synchronizer sync(pairing_config(0));
  sync.set_expected_streams(true, false, false);
  sync.push_radar(test::radar_scan(1, 100 * kMs, 3));
  sync.push_radar(test::radar_scan(2, 100 * kMs, 5));  // same stamp (as when two frame files hold one scan)
  sync.push_camera(test::camera_frame(1, 100 * kMs));
  sync.push_camera(test::camera_frame(1, 100 * kMs));
  sync.mark_end_of_stream(Stream::kRadar);
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].radar_frame == 1);
  CHECK(frames[0].points.size() == 3);
  CHECK(sync.counters().stream(Stream::kRadar).duplicates == 1);
  CHECK(sync.counters().stream(Stream::kCamera).duplicates == 1);
}

TEST_CASE("out-of-order camera frames are released in stamp order, too-late ones dropped",
          "[sync][hygiene]") {
  Synchronizer sync(pairing_config(0));
  sync.set_expected_streams(false, false, false);
  sync.push_camera(test::camera_frame(2, 133 * kMs));
  sync.push_camera(test::camera_frame(1, 100 * kMs));
  auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].frame == 1);
  CHECK(frames[1].frame == 2);
  CHECK(sync.counters().stream(Stream::kCamera).out_of_order == 1);
  sync.push_camera(test::camera_frame(0, 66 * kMs));  // older than what was released
  CHECK(sync.poll(0, true).empty());
  CHECK(sync.counters().stream(Stream::kCamera).late_dropped == 1);
}

TEST_CASE("jumping stamps are counted; a backward jump starts a new epoch", "[sync][hygiene]") {
  SyncConfig config = pairing_config(0);
  config.jump_threshold_ns = 1000 * kMs;
  Synchronizer sync(config);
  sync.set_expected_streams(true, false, false);
  sync.push_radar(test::radar_scan(1, 10'000 * kMs));
  sync.push_radar(test::radar_scan(2, 20'000 * kMs));  // forward jump: a gap, kept
  CHECK(sync.counters().stream(Stream::kRadar).jumps_forward == 1);
  CHECK(sync.buffered_radar_scans() == 2);
  sync.push_radar(test::radar_scan(3, 100 * kMs));  // backward jump: clock reset
  CHECK(sync.counters().stream(Stream::kRadar).jumps_backward == 1);
  CHECK(sync.buffered_radar_scans() == 1);

  sync.push_camera(test::camera_frame(1, 30'000 * kMs));
  sync.push_camera(test::camera_frame(2, 110 * kMs));  // camera clock reset too
  CHECK(sync.counters().stream(Stream::kCamera).jumps_backward == 1);
  sync.push_radar(test::radar_scan(4, 200 * kMs));
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].frame == 1);
  CHECK((frames[0].flags & kSyncForcedRelease) != 0);
  CHECK(frames[1].frame == 2);
  CHECK(frames[1].radar_frame == 3);
  CHECK((frames[1].flags & kSyncForcedRelease) == 0);
}

TEST_CASE("a stalled radar stream cannot grow the pending frames beyond the cap", "[sync][missing]") {
  SyncConfig config = pairing_config(0);
  config.max_pending_frames = 10;
  Synchronizer sync(config);
  for (int i = 0; i < 25; ++i)
    sync.push_camera(test::camera_frame(static_cast<std::uint32_t>(i + 1), i * 33 * kMs));
  CHECK(sync.pending_frames() == 10);
  const auto frames = sync.poll(0, true);
  CHECK(frames.size() == 15);
  CHECK(sync.counters().forced_releases == 15);
  for (const auto& f : frames)
    CHECK((f.flags & kSyncForcedRelease) != 0);
}

TEST_CASE("scans never paired are counted when discarded", "[sync][pairing]") {
  Synchronizer sync(pairing_config(0));
  sync.set_expected_streams(true, false, false);
  for (int k = 0; k < 10; ++k)
    sync.push_radar(test::radar_scan(static_cast<std::uint32_t>(k), k * 66 * kMs));
  sync.push_camera(test::camera_frame(1, 600 * kMs));
  sync.mark_end_of_stream(Stream::kRadar);
  const auto frames = sync.poll(0, true);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].radar_frame == 9);
  CHECK(sync.counters().radar_scans_unpaired == 9);  // scans 0..8 are too old for this and any later frame
}

TEST_CASE("read_sync_config defaults the tolerance to half the radar period and rejects bad values",
          "[sync][config]") {
  auto reader = config::ConfigReader::from_string("sync:\n  pairing:\n    radar_period_ms: 100\n");
  REQUIRE(reader);
  const SyncConfig c = read_sync_config(*reader);
  CHECK(reader->finish().is_ok());
  CHECK(c.radar_period_ns == 100 * kMs);
  CHECK(c.tolerance_ns == 50 * kMs);

  auto bad = config::ConfigReader::from_string(
      "sync:\n  pairing:\n    tolerance_ms: -1\n    time_offset_source: guess\n  pose:\n    velocity_source: "
      "x\n");
  REQUIRE(bad);
  (void)read_sync_config(*bad);
  const Status s = bad->finish();
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("sync.pairing.tolerance_ms"));
  CHECK_THAT(s.message(), Catch::Contains("sync.pairing.time_offset_source"));
  CHECK_THAT(s.message(), Catch::Contains("sync.pose.velocity_source"));
}

TEST_CASE("the deployed sync.yaml loads without problems", "[sync][config]") {
  auto reader = config::ConfigReader::from_file(std::string(USVT_SOURCE_DIR) + "/deploy/config/sync.yaml");
  REQUIRE(reader);
  const SyncConfig c = read_sync_config(*reader);
  reader->accept_subtree("sync.calibration");
  const Status s = reader->finish();
  INFO(s.message());
  CHECK(s.is_ok());
  CHECK(validate(c).is_ok());
}

}  // namespace
}  // namespace usvt::sync
