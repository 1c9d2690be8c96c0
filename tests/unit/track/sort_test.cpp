// OC-SORT rules: output rule (min_hits), observation-centric re-update after a gap, max_age removal.
#include <catch2/catch.hpp>

#include <set>

#include "test_util.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

TEST_CASE("OC-SORT outputs tracks in the first min_hits frames and then after min_hits consecutive hits",
          "[track][ocsort]") {
  auto t = make(reference(TrackerKind::kOcSort));
  CHECK(t->update(frame(1, {det(10, 10, 40, 40, 0.9)})).size() == 1);
  // A second object appears on frame 4: it needs three consecutive hits before it is output.
  for (std::uint32_t f = 2; f <= 3; ++f)
    t->update(frame(f, {det(10, 10, 40, 40, 0.9)}));
  CHECK(t->update(frame(4, {det(10, 10, 40, 40, 0.9), det(400, 400, 40, 40, 0.9)})).size() == 1);
  CHECK(t->update(frame(5, {det(10, 10, 40, 40, 0.9), det(400, 400, 40, 40, 0.9)})).size() == 1);
  CHECK(t->update(frame(6, {det(10, 10, 40, 40, 0.9), det(400, 400, 40, 40, 0.9)})).size() == 1);
  CHECK(t->update(frame(7, {det(10, 10, 40, 40, 0.9), det(400, 400, 40, 40, 0.9)})).size() == 2);
}

TEST_CASE("OC-SORT outputs the detection box of the frame and ids from 1", "[track][ocsort]") {
  auto t = make(reference(TrackerKind::kOcSort));
  const auto out = t->update(frame(1, {det(12.5, 20.25, 40, 30, 0.9)}));
  REQUIRE(out.size() == 1);
  CHECK(out[0].id == 1);
  // A new track is output from its Kalman state: w = sqrt(s * r) with r = w / (h + 1e-6).
  CHECK(out[0].box.left == Approx(12.5).margin(1e-4));
  CHECK(out[0].box.width == Approx(40.0).margin(1e-4));
  const auto second = t->update(frame(2, {det(13.5, 20.25, 40, 30, 0.9)}));
  REQUIRE(second.size() == 1);
  CHECK(second[0].box.left == 13.5);  // the last observation itself
}

TEST_CASE("OC-SORT re-update after a gap continues the id with the velocity of the virtual path",
          "[track][ocsort]") {
  // Constant motion of 6 px/frame, unseen on frames 11..14 while the filter coasts.
  auto t = make(reference(TrackerKind::kOcSort));
  auto box_at = [](std::uint32_t f) { return det(100.0 + 6.0 * f, 200, 60, 40, 0.9); };
  for (std::uint32_t f = 1; f <= 10; ++f)
    t->update(frame(f, {box_at(f)}));
  for (std::uint32_t f = 11; f <= 14; ++f)
    CHECK(t->update(frame(f, {})).empty());
  for (std::uint32_t f = 15; f <= 17; ++f)
    t->update(frame(f, {box_at(f)}));
  const auto out = t->update(frame(18, {box_at(18)}));
  REQUIRE(out.size() == 1);
  CHECK(out[0].id == 1);
  CHECK(t->stats().tracks_created == 1);
  // px/frame * 30 frames/s; the re-update keeps the filter on the true velocity.
  CHECK(out[0].velocity_u_pxps == Approx(6.0 * 30.0).epsilon(0.05));
}

TEST_CASE("OC-SORT removes a tracker after max_age frames without update", "[track][ocsort]") {
  auto t = make(reference(TrackerKind::kOcSort));
  for (std::uint32_t f = 1; f <= 3; ++f)
    t->update(frame(f, {det(100, 100, 50, 50, 0.9)}));
  for (std::uint32_t f = 4; f <= 35; ++f)
    t->update(frame(f, {}));
  for (std::uint32_t f = 36; f <= 39; ++f)
    t->update(frame(f, {det(100, 100, 50, 50, 0.9)}));
  CHECK(t->stats().tracks_created == 2);
}

TEST_CASE("Hybrid-SORT keeps one id across a gap and through a crossing of two objects",
          "[track][hybridsort]") {
  auto t = make(reference(TrackerKind::kHybridSort));
  // Two boats moving towards each other on different rows; one is missed on frames 9..10.
  auto dets_at = [](std::uint32_t f) {
    std::vector<usvt::Detection> d{det(100.0 + 8.0 * f, 100, 60, 40, 0.9)};
    if (f < 9 || f > 10) d.push_back(det(400.0 - 8.0 * f, 125, 60, 40, 0.85));
    return d;
  };
  std::set<std::uint64_t> ids;
  for (std::uint32_t f = 1; f <= 30; ++f)
    for (const auto& o : t->update(frame(f, dets_at(f))))
      ids.insert(o.id);
  CHECK(ids == std::set<std::uint64_t>{1, 2});
  CHECK(t->stats().tracks_created == 2);
}
