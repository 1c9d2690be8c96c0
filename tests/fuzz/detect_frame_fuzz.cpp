// libFuzzer target: a camera frame through the detector (header check, JPEG or BGR8 decode, the classic
// backend, camera motion). Any frame must give detections or a counted error, never a crash: each input is
// sent twice, as frames 1 and 2 of a fresh sequence, so the motion estimate also runs on a pair.
//
// Input: byte 0 picks the encoding (even: JPEG, the rest of the input is the file; odd: BGR8, bytes 1-2 are
// width and height in pixels, the rest the pixels); byte 0 bit 1 clears the size metadata of a JPEG (or PNG),
// bit 2 makes it one pixel wider than the header says.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <spdlog/spdlog.h>

#include "fuzz_common.hpp"
#include "usvt/common/jpeg_header.hpp"
#include "usvt/detect/config.hpp"
#include "usvt/detect/detector.hpp"

namespace {

usvt::detect::DetectorConfig fuzz_config() {
  usvt::detect::DetectorConfig config;
  config.backend = usvt::detect::Backend::kClassic;
  config.motion.enabled = true;
  config.classic.decode_reduction = 1;  // small fuzz images still reach the water, shoreline and blob steps
  return config;
}

void check_frame(const usvt::FrameDetections& out, const usvt::CameraFrame& frame,
                 const usvt::detect::DetectorConfig& config) {
  USVT_FUZZ_CHECK(out.sequence == frame.sequence && out.frame == frame.frame);
  USVT_FUZZ_CHECK(static_cast<int>(out.detections.size()) <= config.max_detections);
  for (std::size_t i = 0; i < out.detections.size(); ++i) {
    const auto& d = out.detections[i];
    USVT_FUZZ_CHECK(std::isfinite(d.box.left) && std::isfinite(d.box.top) && std::isfinite(d.box.width) &&
                    std::isfinite(d.box.height));
    USVT_FUZZ_CHECK(d.box.width > 0.0 && d.box.height > 0.0);
    USVT_FUZZ_CHECK(d.score >= config.score_threshold && d.score <= 1.0);
    if (i > 0) USVT_FUZZ_CHECK(out.detections[i - 1].score >= d.score);
    if (frame.width_px > 0 && frame.height_px > 0) {  // boxes lie in the image
      USVT_FUZZ_CHECK(d.box.left >= -0.5 && d.box.top >= -0.5);
      USVT_FUZZ_CHECK(d.box.left + d.box.width <= frame.width_px + 0.5);
      USVT_FUZZ_CHECK(d.box.top + d.box.height <= frame.height_px + 0.5);
    }
  }
  for (double a : out.motion.affine)
    USVT_FUZZ_CHECK(std::isfinite(a));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  spdlog::set_level(spdlog::level::off);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto config = fuzz_config();
  auto detector = usvt::detect::make_detector(config);
  USVT_FUZZ_CHECK(detector.has_value());
  usvt::CameraFrame frame;
  frame.sequence = "fuzz";
  if ((data[0] & 1U) == 0) {
    frame.encoding = usvt::ImageEncoding::kJpeg;
    frame.data.assign(data + 1, data + size);
    // Metadata as ingest fills it (from the header), unless cleared.
    if ((data[0] & 2U) == 0) {
      if (auto header = usvt::check_jpeg(frame.data.data(), frame.data.size())) {
        frame.width_px = header->width_px + ((data[0] & 4U) != 0 ? 1U : 0U);
        frame.height_px = header->height_px;
      }
    }
  } else {
    if (size < 3) return 0;
    frame.encoding = usvt::ImageEncoding::kBgr8;
    frame.width_px = data[1];
    frame.height_px = data[2];
    frame.data.assign(data + 3, data + size);
  }
  std::uint64_t errors = 0;
  for (std::uint32_t index = 1; index <= 2; ++index) {
    frame.frame = index;
    auto out = (*detector)->detect(frame);
    if (out) {
      check_frame(*out, frame, config);
    } else {
      ++errors;
      USVT_FUZZ_CHECK(!out.status().message().empty());
    }
  }
  const auto health = (*detector)->health();
  USVT_FUZZ_CHECK(health.frames_in == 2 && health.frames_ok + health.frames_failed == 2);
  USVT_FUZZ_CHECK(health.frames_failed == errors);
  USVT_FUZZ_CHECK(health.decode_failures + health.bad_frames + health.inference_failures == errors);
  return 0;
}
