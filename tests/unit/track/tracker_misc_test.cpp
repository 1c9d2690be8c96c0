// Per-class separation, BoT-SORT camera-motion compensation, snapshot/restore, configuration.
#include <catch2/catch.hpp>

#include <set>

#include "test_util.hpp"
#include "usvt/common/config.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

TEST_CASE("Per-class tracking never mixes classes and keeps ids unique", "[track][perclass]") {
  TrackerConfig config = reference(TrackerKind::kByteTrack);
  config.per_class = true;
  auto t = make(config);
  t->update(frame(1, {det(100, 100, 50, 50, 0.9, 0), det(300, 100, 50, 50, 0.9, 1)}));
  // The class-0 object is now detected as class 1 at the same place: a new class-1 track, not a continuation.
  t->update(frame(2, {det(100, 100, 50, 50, 0.9, 1), det(300, 100, 50, 50, 0.9, 1)}));
  const auto out = t->update(frame(3, {det(100, 100, 50, 50, 0.9, 1), det(300, 100, 50, 50, 0.9, 1)}));
  std::set<std::uint64_t> ids;
  for (const auto& o : out) {
    CHECK(o.class_id == 1);
    ids.insert(o.id);
  }
  CHECK(ids == std::set<std::uint64_t>{2, 3});
  SECTION("without per-class tracking the track continues and its class follows the score-weighted vote") {
    auto mixed = make(reference(TrackerKind::kByteTrack));
    mixed->update(frame(1, {det(100, 100, 50, 50, 0.9, 0)}));
    auto o2 = mixed->update(frame(2, {det(100, 100, 50, 50, 0.7, 1)}));
    REQUIRE(o2.size() == 1);
    CHECK(o2[0].class_id == 0);
    auto o3 = mixed->update(frame(3, {det(100, 100, 50, 50, 0.7, 1)}));
    REQUIRE(o3.size() == 1);
    CHECK(o3[0].id == 1);
    CHECK(o3[0].class_id == 1);
  }
}

TEST_CASE("BoT-SORT compensates a known global shift", "[track][botsort]") {
  // The camera pans: every box moves 45 px/frame to the right; GlobalMotion says so.
  for (bool cmc : {true, false}) {
    TrackerConfig config = reference(TrackerKind::kBotSort);
    config.botsort.camera_motion_compensation = cmc;
    auto t = make(config);
    std::set<std::uint64_t> ids;
    for (std::uint32_t f = 1; f <= 8; ++f) {
      FrameInput in = frame(f, {det(100.0 + 45.0 * f, 100, 40, 40, 0.9)});
      in.motion.valid = f > 1;
      in.motion.affine = {1, 0, 45.0, 0, 1, 0};
      for (const auto& o : t->update(in))
        ids.insert(o.id);
    }
    if (cmc) {
      CHECK(ids == std::set<std::uint64_t>{1});
      CHECK(t->stats().tracks_created == 1);
    } else {
      CHECK(t->stats().tracks_created > 1);
    }
  }
}

TEST_CASE("Snapshot and restore keep ids and continue tracks", "[track][snapshot]") {
  for (TrackerKind kind :
       {TrackerKind::kByteTrack, TrackerKind::kOcSort, TrackerKind::kBotSort, TrackerKind::kHybridSort}) {
    for (bool per_class : {false, true}) {
      TrackerConfig config = reference(kind);
      config.per_class = per_class;
      auto a = make(config);
      auto moving = [](std::uint32_t f) {
        return std::vector<usvt::Detection>{det(100.0 + 3 * f, 100, 50, 50, 0.9),
                                            det(400, 300.0 - 2 * f, 60, 30, 0.8)};
      };
      for (std::uint32_t f = 1; f <= 12; ++f)
        a->update(frame(f, moving(f)));
      const std::vector<std::uint8_t> bytes = a->snapshot();
      auto b = make(config);
      REQUIRE(b->restore(bytes).is_ok());
      CHECK(b->last_id() == a->last_id());
      for (std::uint32_t f = 13; f <= 20; ++f) {
        const auto oa = a->update(frame(f, moving(f)));
        const auto ob = b->update(frame(f, moving(f)));
        REQUIRE(oa.size() == ob.size());
        for (std::size_t k = 0; k < oa.size(); ++k) {
          CHECK(oa[k].id == ob[k].id);
          CHECK(oa[k].box.left == ob[k].box.left);
        }
      }
      // A new object after the restore gets a fresh id.
      const auto before = b->last_id();
      auto with_new = moving(21);
      with_new.push_back(det(800, 800, 40, 40, 0.95));
      b->update(frame(21, with_new));
      CHECK(b->last_id() == before + 1);
    }
  }
}

TEST_CASE("Restore rejects corrupt snapshots and leaves the tracker unchanged", "[track][snapshot]") {
  auto a = make(reference(TrackerKind::kByteTrack));
  a->update(frame(1, {det(10, 10, 40, 40, 0.9)}));
  std::vector<std::uint8_t> bytes = a->snapshot();
  auto b = make(reference(TrackerKind::kByteTrack));
  SECTION("truncated") {
    bytes.resize(bytes.size() - 3);
    CHECK(b->restore(bytes).code() == usvt::StatusCode::kParseError);
    CHECK(b->last_id() == 0);
  }
  SECTION("another tracker kind") {
    auto oc = make(reference(TrackerKind::kOcSort));
    CHECK_FALSE(oc->restore(bytes).is_ok());
  }
  SECTION("empty") {
    CHECK_FALSE(b->restore({}).is_ok());
  }
}

TEST_CASE("Tracker configuration loads from YAML and names bad keys", "[track][config]") {
  SECTION("valid overrides on a preset") {
    auto reader = usvt::config::ConfigReader::from_string(
        "track:\n  tracker: ocsort\n  preset: reference\n  ocsort:\n    use_byte: true\n  rcm:\n    enabled: "
        "true\n    alpha: 0.6\n");
    REQUIRE(reader);
    const TrackerConfig c = load_tracker_config(*reader);
    REQUIRE(reader->finish().is_ok());
    CHECK(c.kind == TrackerKind::kOcSort);
    CHECK(c.ocsort.use_byte);
    CHECK(c.rcm.enabled);
    CHECK(c.rcm.alpha == 0.6);
  }
  SECTION("unknown tracker and out-of-range values are reported with their keys") {
    auto reader =
        usvt::config::ConfigReader::from_string("track:\n  tracker: kalmanator\n  rcm:\n    alpha: 2.0\n");
    REQUIRE(reader);
    (void)load_tracker_config(*reader);
    const usvt::Status s = reader->finish();
    REQUIRE_FALSE(s.is_ok());
    CHECK_THAT(s.message(), Catch::Contains("track.tracker"));
    CHECK_THAT(s.message(), Catch::Contains("rcm.alpha"));
  }
  SECTION("the usvtrack preset carries the paper's thresholds") {
    const TrackerConfig c = make_preset(TrackerKind::kByteTrack, Preset::kUsvtrack);
    CHECK(c.bytetrack.high_thresh == 0.5);
    CHECK(c.bytetrack.low_thresh == 0.1);
    CHECK(c.bytetrack.new_track_thresh == 0.2);
    CHECK(c.bytetrack.track_buffer_frames == 100);
  }
}

TEST_CASE("Tracker configuration names each out-of-range value at its own key and line", "[track][config]") {
  auto reader = usvt::config::ConfigReader::from_string(
      "track:\n  tracker: bytetrack\n  bytetrack:\n    high_thresh: 1.5\n  rcm:\n    lambda: 0\n", "t.yaml");
  REQUIRE(reader);
  (void)load_tracker_config(*reader);
  const usvt::Status s = reader->finish();
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("t.yaml:4: key 'track.bytetrack.high_thresh' must be in [0, 1]"));
  CHECK_THAT(s.message(), Catch::Contains("t.yaml:6: key 'track.rcm.lambda' must be > 0"));
  TrackerConfig bad = make_preset(TrackerKind::kByteTrack, Preset::kUsvtrack);
  bad.rcm.alpha = 2.0;
  const usvt::Status v = validate(bad);
  REQUIRE_FALSE(v.is_ok());
  CHECK_THAT(v.message(), Catch::Contains("tracker configuration: key 'rcm.alpha' must be in [0, 1]"));
}

TEST_CASE("The deployed track.yaml loads without problems", "[track][config]") {
  auto reader =
      usvt::config::ConfigReader::from_file(std::string(USVT_SOURCE_DIR) + "/deploy/config/track.yaml");
  REQUIRE(reader);
  const TrackerConfig c = load_tracker_config(*reader);
  const usvt::Status s = reader->finish();
  INFO(s.to_string());
  REQUIRE(s.is_ok());
  CHECK(c.kind == TrackerKind::kByteTrack);
  CHECK(c.per_class);
  CHECK(c.bytetrack.new_track_thresh == 0.2);
  CHECK_FALSE(c.rcm.enabled);
}
