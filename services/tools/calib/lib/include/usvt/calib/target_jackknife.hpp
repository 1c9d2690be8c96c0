#pragma once
// How well a sequence determines the calibration: the waterline refinement repeated with each target's boxes
// left out (jackknife over targets). A target's model error (hull shape, the bias of its nearest radar
// return) is shared by all its boxes, so the boxes are not independent and the spread between targets, not
// the residual noise, is what limits the estimate.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "usvt/calib/waterline_refinement.hpp"
#include "usvt/common/status.hpp"

namespace usvt::calib {

// How the estimate moves when one target's boxes are left out.
struct TargetInfluence {
  int instance = -1;
  std::size_t boxes = 0;                                          // boxes of that target
  Eigen::Vector3d translation_shift_m = Eigen::Vector3d::Zero();  // leave-one-out minus full, camera axes
  Eigen::Vector3d rotation_shift_deg = Eigen::Vector3d::Zero();
  double offset_shift_ms = 0.0;
};

struct TargetJackknife {
  std::size_t targets = 0;                                     // instances with boxes that have a prediction
  std::size_t solved = 0;                                      // leave-one-out solves that succeeded
  Eigen::Vector3d translation_sd_m = Eigen::Vector3d::Zero();  // camera axes: x right, y down, z forward
  Eigen::Vector3d rotation_sd_deg = Eigen::Vector3d::Zero();   // rotation vector components, camera axes
  double offset_sd_ms = 0.0;
  int most_influential_instance = -1;  // its removal moves the translation most
  double most_influential_shift_m = 0.0;
  std::vector<TargetInfluence> influence;  // one per successful leave-one-out solve, by instance
};

// Instances with both boxes and radar footprints.
std::size_t count_targets(const std::vector<RadarFootprint>& footprints,
                          const std::vector<BoxObservation>& boxes);

// `full` is refine_waterline's result on all boxes with `config`; each leave-one-out solve starts from it
// (without the offset profile search). kNotFound with fewer than 3 targets or fewer than 3 successful
// solves: then the spread says nothing.
[[nodiscard]] Expected<TargetJackknife> jackknife_by_target(const std::vector<RadarFootprint>& footprints,
                                                            const std::vector<BoxObservation>& boxes,
                                                            const Calibration& intrinsics,
                                                            const Refinement& full,
                                                            const RefinementConfig& config);

}  // namespace usvt::calib
