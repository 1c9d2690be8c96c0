#include "frame_order.hpp"

namespace usvt::track {

void FrameOrder::resume(const std::string& sequence, std::uint32_t frame, std::int64_t stamp_ns) {
  sequence_ = sequence;
  newest_ = frame;
  newest_stamp_ = stamp_ns;
  started_ = frame > 0;
  have_stamp_ = stamp_ns > 0;
  new_pass_ = false;
}

bool FrameOrder::accepts(const std::string& sequence, std::uint32_t frame, std::int64_t stamp_ns) const {
  if (!started_ || sequence != sequence_ || new_pass_) return true;
  if (have_stamp_ && stamp_ns > 0) return stamp_ns > newest_stamp_;
  return frame > newest_;
}

void FrameOrder::tracked(const std::string& sequence, std::uint32_t frame, std::int64_t stamp_ns) {
  if (started_ && sequence == sequence_ && (frame <= newest_ || stamp_ns <= newest_stamp_))
    new_pass_ = false;  // the new pass began
  sequence_ = sequence;
  newest_ = frame;
  newest_stamp_ = stamp_ns;
  started_ = true;
  have_stamp_ = stamp_ns > 0;
}

void FrameOrder::end_of_sequence(const std::string& sequence) {
  if (sequence == sequence_) new_pass_ = true;
}

}  // namespace usvt::track
