#pragma once
// How often the camera fails where radar could help, per sequence, from any dataset in the USVTrack layout
// (`usvt-sim failures DIR`, docs/simulator.md "Camera failures"): the share of gt boxes with no detection or
// with only a low-score one, how far gt boxes jump between consecutive frames, and how many radar returns an
// object gets by class and range.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/parse_report.hpp"

namespace usvt::sim {

inline constexpr int kFailureRangeBins = 4;  // 0-50, 50-100, 100-150, >= 150 m

struct SequenceFailures {
  std::string name;
  std::string split;
  std::uint64_t gt_boxes = 0;                // gt rows of active, visible (visibility > 0) objects
  std::uint64_t undetected = 0;              // ... with no detection at IoU >= 0.5
  std::uint64_t low_only = 0;                // ... whose best detection at IoU >= 0.5 scores below low_score
  std::uint64_t consecutive = 0;             // pairs of the same id in consecutive frames
  std::uint64_t consecutive_below_half = 0;  // ... whose boxes overlap at IoU < 0.5
  double consecutive_iou_sum = 0.0;
  // Radar: (scan, instance) pairs and their points, per class (ship, boat, vessel) and range bin.
  std::array<std::array<std::uint64_t, kFailureRangeBins>, 3> radar_objects{};
  std::array<std::array<std::uint64_t, kFailureRangeBins>, 3> radar_points{};
};

// Every sequence of `root` (optionally one split). `low_score`: the high/low boundary of the trackers (0.5).
[[nodiscard]] Expected<std::vector<SequenceFailures>> compute_failures(
    const std::string& root, const std::string& split = "", double low_score = 0.5,
    dataset::ParseReport* report = nullptr);
std::string format_failures_markdown(const std::vector<SequenceFailures>& sequences);

}  // namespace usvt::sim
