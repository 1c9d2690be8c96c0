#pragma once
// When each input stream of a sequence has ended, from the end-of-sequence marker and the writers' sequence
// numbers. No DDS, no clock of its own: arrival times are passed in.
//
// The marker (usvt/control/end_of_sequence) announces, per stream, the sequence number of the last sample its
// writer published (a writer numbers its samples 1, 2, ...). It travels on its own topic and can overtake the
// last samples, so a stream has ended once the marker is here and a sample with the announced number (or a
// later one) has arrived. Counting the samples received instead would never end a stream for a process that
// was restarted mid-sequence: it never receives what was published while it was down.
//
// A stream whose last announced sample may never come gets a grace period: after the marker, once nothing has
// arrived on the stream for `grace_ns`, the stream is given up (counted). That is the case for a process that
// did not see the stream from its first sample without a gap (restarted, started late, or samples lost), and
// for every stream outside lockstep (best-effort samples may be lost), and for a stream of which nothing
// arrived. In lockstep, a stream seen complete from its first sample waits for the announced one exactly:
// reliable delivery brings it.
//
// A sequence number not above the previous one starts a new writer (a restarted producer numbers from 1
// again); the stream then counts as complete only if that writer's first sample is number 1.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "usvt/sync/synchronizer.hpp"

namespace usvt::sync {

class StreamEnds {
 public:
  // `grace_ns`: quiet time after the marker before a stream that may miss its last sample is given up.
  StreamEnds(std::int64_t grace_ns, bool lockstep) : grace_ns_(grace_ns), lockstep_(lockstep) {}

  // A sample of `stream` with its writer's sequence number arrived at `now_ns`.
  void received(Stream stream, std::uint64_t seq, std::int64_t now_ns);
  // The end-of-sequence marker: the last sequence number of each stream (0: the stream published nothing).
  void end_of_sequence(const std::array<std::uint64_t, kNumStreams>& last_seq, std::int64_t now_ns);

  struct Ended {
    Stream stream;
    bool given_up = false;  // ended by the grace period, without the announced last sample
  };
  // The streams that ended since the last call (each stream once per sequence).
  [[nodiscard]] std::vector<Ended> poll(std::int64_t now_ns);

  [[nodiscard]] bool has_end() const { return announced_.has_value(); }
  [[nodiscard]] bool ended(Stream stream) const { return state(stream).ended; }
  [[nodiscard]] bool all_ended() const;
  [[nodiscard]] std::uint64_t last_seq(Stream stream) const { return state(stream).last_seq; }
  [[nodiscard]] std::uint64_t announced(Stream stream) const {
    return announced_ ? (*announced_)[static_cast<std::size_t>(stream)] : 0;
  }
  // Streams given up by the grace period, over all sequences.
  [[nodiscard]] std::uint64_t given_up() const { return given_up_; }

  // A new sequence: forgets the marker and every stream's numbers (keeps the given-up count).
  void reset();

 private:
  struct State {
    std::uint64_t last_seq = 0;
    bool complete = false;  // seen from sample 1 without a gap
    bool ended = false;
    std::int64_t last_arrival_ns = 0;
  };
  [[nodiscard]] const State& state(Stream stream) const { return streams_[static_cast<std::size_t>(stream)]; }

  std::int64_t grace_ns_;
  bool lockstep_;
  std::array<State, kNumStreams> streams_{};
  std::optional<std::array<std::uint64_t, kNumStreams>> announced_;
  std::int64_t end_arrival_ns_ = 0;
  std::uint64_t given_up_ = 0;
};

}  // namespace usvt::sync
