#pragma once
// Cheap structural check of JPEG bytes, without decoding: SOI at the start, EOI at the end (trailing zero
// padding tolerated), and a walk over the marker segments up to the first SOF header, which gives the image
// size.

#include <cstddef>
#include <cstdint>

#include "usvt/common/status.hpp"

namespace usvt {

struct JpegInfo {
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
};

// kParseError with the reason ("no SOI marker", "no EOI marker (truncated?)", "segment runs past the end",
// "no SOF marker before scan data") when the bytes are not a complete JPEG.
[[nodiscard]] Expected<JpegInfo> check_jpeg(const std::uint8_t* data, std::size_t size);

}  // namespace usvt
