// libFuzzer target: the JPEG header check (`check_jpeg`, used by ingest and detect before decoding). Any
// input must be accepted or refused without reading past its end; an accepted input has a width, and trailing
// zero padding does not change the answer.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_common.hpp"
#include "usvt/common/jpeg_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // An exact-size copy, so ASan sees any read past the end.
  const std::vector<std::uint8_t> bytes(data, data + size);
  auto info = usvt::check_jpeg(bytes.empty() ? nullptr : bytes.data(), bytes.size());
  if (info) {
    USVT_FUZZ_CHECK(info->width_px > 0);
  } else {
    USVT_FUZZ_CHECK(!info.status().message().empty());
  }
  std::vector<std::uint8_t> padded = bytes;
  padded.resize(padded.size() + 7, 0);
  auto again = usvt::check_jpeg(padded.data(), padded.size());
  if (info) {
    USVT_FUZZ_CHECK(again && again->width_px == info->width_px && again->height_px == info->height_px);
  }
  return 0;
}
