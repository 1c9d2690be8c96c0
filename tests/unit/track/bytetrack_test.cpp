// ByteTrack rules, each at its boundary, against the reference semantics.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "test_util.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

namespace {

std::set<std::uint64_t> ids(const std::vector<usvt::TrackOutput>& out) {
  std::set<std::uint64_t> s;
  for (const auto& t : out)
    s.insert(t.id);
  return s;
}

}  // namespace

TEST_CASE("ByteTrack score thresholds at their exact boundaries", "[track][bytetrack]") {
  SECTION("a score equal to track_thresh is neither high nor low and starts nothing") {
    auto t = make(reference(TrackerKind::kByteTrack));
    CHECK(t->update(frame(1, {det(10, 10, 40, 40, 0.5)})).empty());
    CHECK(t->stats().tracks_created == 0);
  }
  SECTION("a score equal to the new-track threshold (track_thresh + 0.1) starts a track") {
    auto t = make(reference(TrackerKind::kByteTrack));
    CHECK(t->update(frame(1, {det(10, 10, 40, 40, 0.6)})).size() == 1);
  }
  SECTION("a high score below the new-track threshold starts nothing") {
    auto t = make(reference(TrackerKind::kByteTrack));
    CHECK(t->update(frame(1, {det(10, 10, 40, 40, 0.59)})).empty());
  }
  SECTION("a low score (0.1 < s < 0.5) keeps a tracked track, 0.1 itself does not") {
    auto t = make(reference(TrackerKind::kByteTrack));
    t->update(frame(1, {det(10, 10, 40, 40, 0.9)}));
    CHECK(t->update(frame(2, {det(10, 10, 40, 40, 0.11)})).size() == 1);
    CHECK(t->update(frame(3, {det(10, 10, 40, 40, 0.1)})).empty());
  }
}

TEST_CASE("ByteTrack activates tracks on frame 1 at once, later ones after a second hit",
          "[track][bytetrack]") {
  auto t = make(reference(TrackerKind::kByteTrack));
  CHECK(t->update(frame(1, {det(10, 10, 40, 40, 0.9)})).size() == 1);
  CHECK(t->update(frame(2, {det(10, 10, 40, 40, 0.9), det(300, 300, 40, 40, 0.9)})).size() == 1);
  const auto third = t->update(frame(3, {det(10, 10, 40, 40, 0.9), det(300, 300, 40, 40, 0.9)}));
  CHECK(ids(third) == std::set<std::uint64_t>{1, 2});
}

TEST_CASE("ByteTrack lost tracks are re-found within the buffer and removed after it", "[track][bytetrack]") {
  // Seen on frames 1..5, then absent; max_time_lost = 30 frames.
  auto run_until = [](std::uint32_t reappear) {
    auto t = make(reference(TrackerKind::kByteTrack));
    for (std::uint32_t f = 1; f <= 5; ++f)
      t->update(frame(f, {det(100, 100, 50, 50, 0.9)}));
    for (std::uint32_t f = 6; f < reappear; ++f)
      REQUIRE(t->update(frame(f, {})).empty());
    t->update(frame(reappear, {det(100, 100, 50, 50, 0.9)}));
    return ids(t->update(frame(reappear + 1, {det(100, 100, 50, 50, 0.9)})));
  };
  SECTION("re-found 30 frames after the last hit keeps the id") {
    CHECK(run_until(35) == std::set<std::uint64_t>{1});
  }
  SECTION("31 frames after: still in the pool when stage 1 runs, so re-found") {
    CHECK(run_until(36) == std::set<std::uint64_t>{1});
  }
  SECTION("well after the buffer a new id is given") {
    CHECK(run_until(40) == std::set<std::uint64_t>{2});
  }
}

TEST_CASE("ByteTrack unconfirmed tracks without a second hit are removed", "[track][bytetrack]") {
  auto t = make(reference(TrackerKind::kByteTrack));
  t->update(frame(1, {}));
  t->update(frame(2, {det(10, 10, 40, 40, 0.9)}));
  t->update(frame(3, {}));
  // The detection again: the unconfirmed track is gone, a new one (id 2) starts.
  t->update(frame(4, {det(10, 10, 40, 40, 0.9)}));
  CHECK(ids(t->update(frame(5, {det(10, 10, 40, 40, 0.9)}))) == std::set<std::uint64_t>{2});
}

TEST_CASE("ByteTrack duplicate removal keeps the longer-lived of a tracked/lost pair", "[track][bytetrack]") {
  // Track 1 on frames 1..10 at x=100, then a second object (track 2) slides onto its lost position; when they
  // overlap (IoU distance < 0.15) the younger tracked one is dropped and track 1 is re-found next frame.
  auto t = make(reference(TrackerKind::kByteTrack));
  std::uint32_t f = 1;
  for (; f <= 10; ++f)
    t->update(frame(f, {det(100, 100, 50, 50, 0.9)}));
  const double xs[] = {170, 160, 148, 135, 122, 110, 102, 100, 100};
  std::vector<std::set<std::uint64_t>> seen;
  for (double x : xs)
    seen.push_back(ids(t->update(frame(f++, {det(x, 100, 50, 50, 0.9)}))));
  CHECK(seen[5] == std::set<std::uint64_t>{2});  // frame 16
  CHECK(seen[6].empty());                        // frame 17: track 2 dropped as duplicate of lost track 1
  CHECK(seen[7] == std::set<std::uint64_t>{1});  // frame 18: track 1 re-found
  CHECK(seen[8] == std::set<std::uint64_t>{1});
}

TEST_CASE("Invalid detection boxes are dropped and counted", "[track][bytetrack]") {
  auto t = make(reference(TrackerKind::kByteTrack));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(t->update(frame(1, {det(nan, 10, 40, 40, 0.9), det(10, 10, 0, 40, 0.9), det(10, 10, 40, 40, 0.9)}))
            .size() == 1);
  CHECK(t->stats().invalid_detections == 2);
}
