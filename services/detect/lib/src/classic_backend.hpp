#pragma once
#include <memory>

#include "backend.hpp"
#include "usvt/detect/config.hpp"

namespace usvt::detect {

// Model-free water-scene detector (method in docs/detect.md).
Expected<std::unique_ptr<DetectorBackend>> make_classic_backend(const ClassicConfig& config);

// Horizon y [work px] at column x of a work image: y = intercept + slope * x. Rows above are sky.
struct HorizonLine {
  double intercept = 0.0;
  double slope = 0.0;
  bool found = false;  // false: no horizon edge, the whole image is treated as water
  [[nodiscard]] double at(double x) const { return intercept + slope * x; }
};
// Exposed for tests: the horizon estimate of a BGR8 image.
HorizonLine estimate_horizon(const cv::Mat& bgr, const ClassicConfig& config);

}  // namespace usvt::detect
