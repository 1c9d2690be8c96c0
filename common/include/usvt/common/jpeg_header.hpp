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

// kParseError with the reason, and where a segment is involved its marker and byte offset ("no SOI marker
// at the start", "no EOI marker at the end (truncated?)", "segment FFC4 at byte 20 (length 418) runs past the
// end at 300", "no SOF marker before the scan data") when the bytes are not a complete JPEG.
[[nodiscard]] Expected<JpegInfo> check_jpeg(const std::uint8_t* data, std::size_t size);

}  // namespace usvt
