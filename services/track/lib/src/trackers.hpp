#pragma once
// Private constructors of the tracker policies (the factory in tracker.cpp picks one).

#include <cstdint>
#include <limits>
#include <memory>

#include "usvt/track/tracker.hpp"

namespace usvt::track::detail {

// Shared between the per-class sub-trackers so that ids stay unique across classes.
struct IdCounter {
  std::uint64_t last = 0;
  std::uint64_t next() { return ++last; }
};

inline constexpr int kAllClasses = std::numeric_limits<int>::min();

// class_filter != kAllClasses: the sub-tracker of one class (only its detections are given to it by the
// caller).
std::unique_ptr<Tracker> make_two_stage_tracker(const TrackerConfig& config, std::shared_ptr<IdCounter> ids,
                                                int class_filter);
std::unique_ptr<Tracker> make_sort_tracker(const TrackerConfig& config, std::shared_ptr<IdCounter> ids,
                                           int class_filter);
std::unique_ptr<Tracker> make_per_class_tracker(const TrackerConfig& config);

}  // namespace usvt::track::detail
