#pragma once
// Internal: the per-backend part of a Detector, and the decoded image it works on.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "usvt/common/status.hpp"
#include "usvt/types/perception.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::detect {

// A decoded frame: BGR8 pixels (or, when only grey was asked for, 8-bit grey pixels) of the full image
// reduced by `to_full` (full-resolution px = image px * to_full). Exactly one of `bgr` and `grey` is set.
struct DecodedImage {
  cv::Mat bgr;
  cv::Mat grey;
  double to_full_x = 1.0;
  double to_full_y = 1.0;
  int full_width = 0;
  int full_height = 0;
};

class DetectorBackend {
 public:
  virtual ~DetectorBackend() = default;
  // JPEG reduction (1, 2, 4, 8) the backend wants; 0: no pixels needed (file backend).
  [[nodiscard]] virtual int decode_reduction(int full_width, int full_height) const = 0;
  // Detections in full-resolution pixels, any order, not yet thresholded or capped.
  [[nodiscard]] virtual Expected<std::vector<Detection>> run(const CameraFrame& frame,
                                                             const DecodedImage& image) = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  // The backend's own steps as "name mean_ms, ..." over `frames` frames; empty when it does not time them.
  [[nodiscard]] virtual std::string timing(std::uint64_t /*frames*/) const { return {}; }
};

// Largest frame decoded; larger sizes in a header or the metadata are refused as bad input (a few bytes of
// progressive JPEG can otherwise make the decoder allocate gigabytes).
constexpr std::uint32_t kMaxImageSidePx = 16384;
constexpr std::uint64_t kMaxImagePixels = 1ULL << 26U;  // 67 Mpx: 8K UHD is 33

enum class DecodeColour { kBgr, kGrey };

// Decodes a frame (JPEG at 1/reduction size, or BGR8 as given, then resized by 1/reduction), in colour or
// grey (a JPEG's grey is its luma plane, which libjpeg hands over without the colour conversion). Errors as
// Detector::detect documents; `decode_failure` tells which counter to bump.
Expected<DecodedImage> decode_frame(const CameraFrame& frame, int reduction, DecodeColour colour,
                                    bool& decode_failure);

}  // namespace usvt::detect
