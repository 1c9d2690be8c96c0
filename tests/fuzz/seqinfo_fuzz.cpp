// libFuzzer target: seqinfo.ini parser. Any input must parse or fail cleanly; a parsed SeqInfo written back
// out must read back to the same fields.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "usvt/dataset/seqinfo.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto info = usvt::dataset::parse_seqinfo(text, "seqinfo.ini");
  if (!info) {
    USVT_FUZZ_CHECK(!info.status().message().empty());
    return 0;
  }
  auto again = usvt::dataset::parse_seqinfo(usvt::dataset::format_seqinfo(*info), "seqinfo.ini");
  USVT_FUZZ_CHECK(again.has_value());
  USVT_FUZZ_CHECK(again->name == info->name && again->im_dir == info->im_dir);
  USVT_FUZZ_CHECK(again->frame_rate_hz == info->frame_rate_hz && again->seq_length == info->seq_length);
  USVT_FUZZ_CHECK(again->im_width_px == info->im_width_px && again->im_height_px == info->im_height_px);
  USVT_FUZZ_CHECK(again->im_ext == info->im_ext && again->extra == info->extra);
  return 0;
}
