#pragma once
// Track ids for detections, so that usvt-calib can use a detector's boxes (det.txt has no ids) instead of the
// ground truth: a camera-only ByteTrack pass (usvt::track, reference settings) links each frame's detections,
// and every tracked box is given as the detection the track matched in that frame, not as the filter's box
// (the Kalman filter's lag would shift the estimated time offset).

#include <cstdint>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/types/geometry.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::calib {

struct TrackedBox {
  std::uint32_t frame = 0;  // 1-based
  int id = 0;               // track id >= 1, or -1: a detection no track took
  int class_id = -1;        // the detection's class, -1 none
  double score = 0.0;
  BoxTlwh box;  // the detection's own box
};

struct DetectionTrackingConfig {
  double frame_rate_hz = 30.0;
  // A track output is tied to the detection of its frame with the largest IoU, if at least this.
  double min_iou = 0.5;
};

// detections[k] are frame k + 1's detections (class_id -1: none). Every detection is returned once, in frame
// order, with its track's id or -1. kInvalidArgument for a bad configuration.
[[nodiscard]] Expected<std::vector<TrackedBox>> track_detections(
    const std::vector<std::vector<Detection>>& detections, const DetectionTrackingConfig& config);

}  // namespace usvt::calib
