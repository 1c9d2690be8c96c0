// The end of each input stream, from the end-of-sequence marker and the writers' sequence numbers: a process
// restarted mid-sequence ends its streams too; a stream whose last sample may never come is given up after a
// quiet grace period; in lockstep, a stream seen complete waits for its last sample exactly.

#include <catch2/catch.hpp>

#include "usvt/sync/stream_ends.hpp"

namespace usvt::sync {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kGrace = 2000 * kMs;

// Delivers samples first..last of `stream`, one per ms from `t`; returns the time after the last.
std::int64_t deliver(StreamEnds& ends, Stream stream, std::uint64_t first, std::uint64_t last,
                     std::int64_t t) {
  for (std::uint64_t seq = first; seq <= last; ++seq)
    ends.received(stream, seq, t += kMs);
  return t;
}

bool ended_now(const std::vector<StreamEnds::Ended>& ended, Stream stream, bool given_up = false) {
  for (const auto& e : ended)
    if (e.stream == stream) return e.given_up == given_up;
  return false;
}

TEST_CASE("a stream ends when the marker and its announced last sample are both here",
          "[sync][stream_ends]") {
  StreamEnds ends(kGrace, true);
  std::int64_t t = deliver(ends, Stream::kCamera, 1, 10, 0);
  t = deliver(ends, Stream::kRadar, 1, 4, t);
  CHECK(ends.poll(t).empty());  // no marker yet

  SECTION("the marker after the samples") {
    ends.end_of_sequence({10, 5, 0, 0}, t);
    const auto ended = ends.poll(t);
    CHECK(ended_now(ended, Stream::kCamera));
    CHECK(ended_now(ended, Stream::kGps));  // announced 0: nothing to wait for
    CHECK(ended_now(ended, Stream::kImu));
    CHECK_FALSE(ends.ended(Stream::kRadar));
    t = deliver(ends, Stream::kRadar, 5, 5, t);
    const auto radar = ends.poll(t);
    REQUIRE(radar.size() == 1);
    CHECK(ended_now(radar, Stream::kRadar));
    CHECK(ends.all_ended());
    CHECK(ends.given_up() == 0);
    CHECK(ends.poll(t + 10 * kGrace).empty());  // each stream ends once
  }
  SECTION("a stream seen complete in lockstep waits for its last sample beyond the grace period") {
    ends.end_of_sequence({10, 5, 0, 0}, t);
    (void)ends.poll(t);
    CHECK(ends.poll(t + 100 * kGrace).empty());
    CHECK_FALSE(ends.ended(Stream::kRadar));
  }
}

TEST_CASE("a restarted process ends its streams from the sequence numbers, not its own counts",
          "[sync][stream_ends]") {
  // The process came up while samples 1-599 of the camera and 1-299 of the radar were already published.
  StreamEnds ends(kGrace, true);
  std::int64_t t = deliver(ends, Stream::kCamera, 600, 900, 0);
  t = deliver(ends, Stream::kRadar, 300, 450, t);
  ends.end_of_sequence({900, 450, 0, 0}, t);
  const auto ended = ends.poll(t);
  CHECK(ended.size() == 4);
  CHECK(ends.all_ended());
  CHECK(ends.given_up() == 0);
}

TEST_CASE("a stream that missed samples is given up after the quiet grace period without its last sample",
          "[sync][stream_ends]") {
  StreamEnds ends(kGrace, true);
  std::int64_t t = deliver(ends, Stream::kCamera, 1, 900, 0);

  SECTION("restarted: the last samples went out before it was matched") {
    t = deliver(ends, Stream::kRadar, 300, 440, t);
    ends.end_of_sequence({900, 450, 0, 0}, t);
    CHECK(ended_now(ends.poll(t), Stream::kCamera));
    CHECK(ends.poll(t + kGrace - 1).empty());
    // A sample that still arrives restarts the quiet period.
    t = deliver(ends, Stream::kRadar, 441, 441, t + kGrace / 2);
    CHECK(ends.poll(t + kGrace - 1).empty());
    const auto ended = ends.poll(t + kGrace);
    CHECK(ended_now(ended, Stream::kRadar, true));
    CHECK(ends.given_up() == 1);
    CHECK(ends.last_seq(Stream::kRadar) == 441);
    CHECK(ends.announced(Stream::kRadar) == 450);
  }
  SECTION("a gap inside the stream") {
    t = deliver(ends, Stream::kRadar, 1, 100, t);
    t = deliver(ends, Stream::kRadar, 103, 449, t);
    ends.end_of_sequence({900, 450, 0, 0}, t);
    (void)ends.poll(t);
    CHECK(ended_now(ends.poll(t + kGrace), Stream::kRadar, true));
  }
  SECTION("nothing received at all on a stream that published samples") {
    ends.end_of_sequence({900, 450, 0, 0}, t);
    (void)ends.poll(t);
    CHECK(ends.poll(t + kGrace - 1).empty());
    CHECK(ended_now(ends.poll(t + kGrace), Stream::kRadar, true));
  }
}

TEST_CASE("outside lockstep a complete stream is given up too once quiet after the marker",
          "[sync][stream_ends]") {
  StreamEnds ends(kGrace, false);
  std::int64_t t = deliver(ends, Stream::kRadar, 1, 449, 0);  // the last best-effort scan was lost
  ends.end_of_sequence({0, 450, 0, 0}, t);
  CHECK(ends.poll(t).size() == 3);
  CHECK(ended_now(ends.poll(t + kGrace), Stream::kRadar, true));
}

TEST_CASE("a writer numbering from 1 again is a new writer, and reset forgets the sequence",
          "[sync][stream_ends]") {
  StreamEnds ends(kGrace, true);
  std::int64_t t = deliver(ends, Stream::kCamera, 1, 500, 0);
  t = deliver(ends, Stream::kCamera, 1, 300, t);  // a restarted producer
  CHECK(ends.last_seq(Stream::kCamera) == 300);
  ends.end_of_sequence({300, 0, 0, 0}, t);
  CHECK(ends.poll(t).size() == 4);

  ends.reset();
  CHECK_FALSE(ends.has_end());
  CHECK_FALSE(ends.ended(Stream::kCamera));
  CHECK(ends.last_seq(Stream::kCamera) == 0);
  CHECK(ends.poll(t).empty());
}

}  // namespace
}  // namespace usvt::sync
