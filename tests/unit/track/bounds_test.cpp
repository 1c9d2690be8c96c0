// Class history (score-weighted votes) and the memory bounds of long runs.
#include <catch2/catch.hpp>

#include <set>

#include "test_util.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

namespace {

const TrackerKind kAllKinds[] = {TrackerKind::kByteTrack, TrackerKind::kBotSort, TrackerKind::kOcSort,
                                 TrackerKind::kHybridSort};

// Objects f - 1 and f of two rows on frame f.
std::vector<usvt::Detection> scene(std::uint32_t f) {
  std::vector<usvt::Detection> dets;
  for (std::uint32_t k = f > 1 ? f - 1 : f; k <= f; ++k)
    for (double y : {100.0, 400.0})
      dets.push_back(det(60.0 * k, y, 40, 40, 0.9));
  return dets;
}

}  // namespace

TEST_CASE("A track reports its score-weighted most likely class, not the class of its last detection",
          "[track][perclass]") {
  for (TrackerKind kind : kAllKinds) {
    CAPTURE(to_string(kind));
    TrackerConfig config = make_preset(kind, Preset::kUsvtrack);
    config.per_class = false;
    auto t = make(config);
    // Class 2 at 0.8 on most frames, class 1 at 0.9 on every third: votes 2 win (about 5.3 vs 3.6 by frame
    // 12).
    std::set<int> reported_after_warmup;
    for (std::uint32_t f = 1; f <= 12; ++f) {
      const bool flicker = f % 3 == 0;
      const auto out = t->update(frame(f, {det(100 + f, 100, 50, 50, flicker ? 0.9 : 0.8, flicker ? 1 : 2)}));
      if (f > 4)
        for (const auto& o : out)
          reported_after_warmup.insert(o.class_id);
    }
    CHECK(reported_after_warmup == std::set<int>{2});
  }
}

TEST_CASE("Per-class mode never associates across classes, for every tracker", "[track][perclass]") {
  for (TrackerKind kind : kAllKinds) {
    CAPTURE(to_string(kind));
    TrackerConfig config = make_preset(kind, Preset::kUsvtrack);
    REQUIRE(config.per_class);
    config.ocsort.min_hits = config.hybridsort.base.min_hits = 0;
    auto t = make(config);
    std::set<std::uint64_t> ids_class0, ids_class1;
    for (std::uint32_t f = 1; f <= 10; ++f) {
      // The same place, class 0 first, class 1 from frame 6 on.
      const int cls = f <= 5 ? 0 : 1;
      for (const auto& o : t->update(frame(f, {det(100 + f, 100, 50, 50, 0.9, cls)}))) {
        CHECK(o.class_id == cls);
        (cls == 0 ? ids_class0 : ids_class1).insert(o.id);
      }
    }
    REQUIRE_FALSE(ids_class0.empty());
    REQUIRE_FALSE(ids_class1.empty());
    for (std::uint64_t id : ids_class1)
      CHECK(ids_class0.count(id) == 0U);
  }
}

TEST_CASE("Memory bounds: lost and unmatched tracks are capped by configuration", "[track][bounds]") {
  for (TrackerKind kind : kAllKinds) {
    CAPTURE(to_string(kind));
    TrackerConfig config = make_preset(kind, Preset::kUsvtrack);
    config.per_class = false;
    config.max_lost_tracks = 5;
    config.max_tracks = 8;
    auto t = make(config);
    // 40 objects, each seen on two frames, then never again: without the bounds all would be kept for the
    // whole buffer.
    for (std::uint32_t f = 1; f <= 20; ++f)
      t->update(frame(f, scene(f)));
    CHECK(t->stats().capped_frames > 0);
    // The snapshot carries every listed track: its size tells the count stays bounded.
    const std::size_t bounded = t->snapshot().size();
    TrackerConfig unbounded_config = config;
    unbounded_config.max_lost_tracks = unbounded_config.max_tracks = 10000;
    auto unbounded = make(unbounded_config);
    for (std::uint32_t f = 1; f <= 20; ++f)
      unbounded->update(frame(f, scene(f)));
    CHECK(unbounded->stats().capped_frames == 0);
    CHECK(bounded < unbounded->snapshot().size());
  }
}

TEST_CASE("Memory bounds: per-class mode keeps at most max_classes sub-trackers and counts the rest",
          "[track][bounds]") {
  TrackerConfig config = make_preset(TrackerKind::kByteTrack, Preset::kUsvtrack);
  config.max_classes = 3;
  auto t = make(config);
  std::vector<usvt::Detection> dets;
  for (int cls = 0; cls < 10; ++cls)
    dets.push_back(det(60.0 * cls, 100, 40, 40, 0.9, cls));
  const auto out = t->update(frame(1, dets));
  CHECK(out.size() == 3);
  CHECK(t->stats().dropped_class_detections == 7);
}
