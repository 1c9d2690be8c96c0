#pragma once
// Frame-to-frame global image motion for camera-motion compensation (BoT-SORT style): corners on a downscaled
// grey image, pyramidal Lucas-Kanade flow to the next frame, a RANSAC partial affine (rotation, uniform
// scale, translation) fit. The result maps previous-frame full-resolution pixels to this frame's. Falls back
// to an invalid GlobalMotion (identity) on the first frame, on black or featureless frames and when the fit
// fails; never throws. Not thread-safe.

#include <cstdint>
#include <memory>

#include "usvt/detect/config.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::detect {

struct MotionCounters {
  std::uint64_t frames = 0;
  std::uint64_t valid = 0;
  std::uint64_t invalid_first_frame = 0;  // no previous frame (first frame, or after a size change)
  std::uint64_t invalid_featureless = 0;  // fewer than min_features corners in the previous frame
  std::uint64_t invalid_fit = 0;          // flow lost or too few RANSAC inliers
};

class MotionEstimator {
 public:
  explicit MotionEstimator(const MotionConfig& config);
  ~MotionEstimator();
  MotionEstimator(MotionEstimator&&) noexcept;
  MotionEstimator& operator=(MotionEstimator&&) noexcept;
  MotionEstimator(const MotionEstimator&) = delete;
  MotionEstimator& operator=(const MotionEstimator&) = delete;

  // `grey`: 8-bit single-channel pixels, row stride `stride` bytes, of an image that is `full_scale` times
  // smaller than the full-resolution frame (1 for full size; detect passes its reduced JPEG decode).
  GlobalMotion update(const std::uint8_t* grey, int width, int height, int stride, double full_scale);
  // BGR8 convenience (3 bytes per pixel).
  GlobalMotion update_bgr(const std::uint8_t* bgr, int width, int height, int stride, double full_scale);

  void reset();  // forget the previous frame (e.g. on a sequence change)
  [[nodiscard]] const MotionCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace usvt::detect
