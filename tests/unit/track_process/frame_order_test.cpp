// The tracker process's guard against frames going backwards within a sequence.
#include <catch2/catch.hpp>

#include "frame_order.hpp"

using usvt::track::FrameOrder;

namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;
constexpr std::int64_t kPeriod = 33'333'333;

std::int64_t stamp(std::uint32_t frame, std::uint32_t pass = 0) {
  return kT0 + (static_cast<std::int64_t>(pass) * 1000 + frame) * kPeriod;
}

}  // namespace

TEST_CASE("frame order: a replay starting again at frame 1 is refused until it passes the newest",
          "[track]") {
  FrameOrder order;
  CHECK(order.accepts("a", 5, stamp(5)));  // the first frame may be any
  for (std::uint32_t f = 5; f <= 131; ++f)
    order.tracked("a", f, stamp(f));
  CHECK_FALSE(order.accepts("a", 1, stamp(1)));
  CHECK_FALSE(order.accepts("a", 131, stamp(131)));  // a duplicate
  CHECK(order.accepts("a", 132, stamp(132)));
  CHECK(order.accepts("b", 1, stamp(1)));  // another sequence starts afresh
  order.tracked("b", 1, stamp(1));
  CHECK_FALSE(order.accepts("b", 1, stamp(1)));
}

TEST_CASE("frame order: a looped replay's next pass (frame back, stamp forward) is accepted", "[track]") {
  FrameOrder order;
  order.tracked("a", 120, stamp(120));
  CHECK(order.accepts("a", 1, stamp(1, 1)));
  order.tracked("a", 1, stamp(1, 1));
  CHECK_FALSE(order.accepts("a", 1, stamp(1, 1)));
  CHECK_FALSE(order.accepts("a", 119, stamp(119)));  // the first pass again: both back
}

TEST_CASE("frame order: after the end-of-sequence marker one new pass may start again", "[track]") {
  FrameOrder order;
  order.tracked("a", 899, stamp(899));
  order.end_of_sequence("b");  // another sequence's marker changes nothing
  CHECK_FALSE(order.accepts("a", 1, stamp(1)));
  order.end_of_sequence("a");
  CHECK(order.accepts("a", 900, stamp(900)));  // a late frame of the pass that ended
  order.tracked("a", 900, stamp(900));
  CHECK(order.accepts("a", 1, stamp(1)));  // the next pass, same stamps (a new replay)
  order.tracked("a", 1, stamp(1));
  order.tracked("a", 2, stamp(2));
  CHECK_FALSE(order.accepts("a", 1, stamp(1)));  // within the new pass: forward again
}

TEST_CASE("frame order: a resumed tracker continues from its predecessor's frame", "[track]") {
  FrameOrder order;
  order.resume("a", 61, stamp(61));
  CHECK_FALSE(order.accepts("a", 61, stamp(61)));
  CHECK_FALSE(order.accepts("a", 1, stamp(1)));
  CHECK(order.accepts("a", 62, stamp(62)));
  CHECK(order.accepts("other", 1, stamp(1)));
  FrameOrder by_index;
  by_index.resume("a", 61, 0);  // stamp not known: the frame index alone decides
  CHECK_FALSE(by_index.accepts("a", 1, stamp(1, 5)));
  CHECK(by_index.accepts("a", 62, stamp(62)));
  FrameOrder nothing;
  nothing.resume("", 0, 0);  // no predecessor frame: anything goes
  CHECK(nothing.accepts("a", 1, stamp(1)));
}
