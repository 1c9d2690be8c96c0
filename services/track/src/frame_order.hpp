#pragma once
// The tracker process's guard against frames going backwards: within a sequence, a frame whose sensor stamp
// is not newer than the newest one tracked is refused (a restarted replay starting again at frame 1, a
// duplicate); by its frame index when a stamp is not known. A looped replay's next pass goes back in frame
// index but on in stamps (one continued stream), so it is tracked; after the sequence's end-of-sequence
// marker one new pass may start again anywhere. Another sequence starts afresh. A resumed tracker starts from
// where its predecessor stopped.

#include <cstdint>
#include <string>

namespace usvt::track {

class FrameOrder {
 public:
  // The predecessor's last sequence and frame (a resumed tracker).
  void resume(const std::string& sequence, std::uint32_t frame, std::int64_t stamp_ns);
  // Whether `frame` (sensor stamp `stamp_ns`) of `sequence` may be tracked now.
  [[nodiscard]] bool accepts(const std::string& sequence, std::uint32_t frame, std::int64_t stamp_ns) const;
  // `frame` of `sequence` was tracked: it is the newest.
  void tracked(const std::string& sequence, std::uint32_t frame, std::int64_t stamp_ns);
  // The end-of-sequence marker of `sequence` arrived: its next pass may start again at any frame.
  void end_of_sequence(const std::string& sequence);

  [[nodiscard]] std::uint32_t newest() const { return newest_; }
  [[nodiscard]] const std::string& sequence() const { return sequence_; }

 private:
  std::string sequence_;
  std::uint32_t newest_ = 0;
  std::int64_t newest_stamp_ = 0;
  bool started_ = false;
  bool have_stamp_ = false;
  bool new_pass_ = false;  // after the marker: the next frame may go back
};

}  // namespace usvt::track
