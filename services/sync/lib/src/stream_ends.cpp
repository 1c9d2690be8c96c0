#include "usvt/sync/stream_ends.hpp"

#include <algorithm>

namespace usvt::sync {

void StreamEnds::received(Stream stream, std::uint64_t seq, std::int64_t now_ns) {
  State& s = streams_[static_cast<std::size_t>(stream)];
  if (s.last_seq == 0 || seq <= s.last_seq) {
    s.complete = seq == 1;  // the first sample, or a new writer
  } else if (seq != s.last_seq + 1) {
    s.complete = false;  // a gap: missed while down, or lost
  }
  s.last_seq = seq;
  s.last_arrival_ns = now_ns;
}

void StreamEnds::end_of_sequence(const std::array<std::uint64_t, kNumStreams>& last_seq,
                                 std::int64_t now_ns) {
  announced_ = last_seq;
  end_arrival_ns_ = now_ns;
}

std::vector<StreamEnds::Ended> StreamEnds::poll(std::int64_t now_ns) {
  std::vector<Ended> ended;
  if (!announced_) return ended;
  for (std::size_t k = 0; k < streams_.size(); ++k) {
    State& s = streams_[k];
    if (s.ended) continue;
    const std::uint64_t last = (*announced_)[k];
    bool given_up = false;
    if (s.last_seq < last) {
      // The announced last sample is not here (yet).
      const bool may_never_come = !lockstep_ || !s.complete;
      const std::int64_t quiet_since = std::max(end_arrival_ns_, s.last_arrival_ns);
      if (!may_never_come || now_ns - quiet_since < grace_ns_) continue;
      given_up = true;
      ++given_up_;
    }
    s.ended = true;
    ended.push_back({static_cast<Stream>(k), given_up});
  }
  return ended;
}

bool StreamEnds::all_ended() const {
  return std::all_of(streams_.begin(), streams_.end(), [](const State& s) { return s.ended; });
}

void StreamEnds::reset() {
  streams_ = {};
  announced_.reset();
  end_arrival_ns_ = 0;
}

}  // namespace usvt::sync
