// libFuzzer target: the track radar CSV (usvt-run's <seq>.radar.csv, read by usvt-viz). Any input must parse
// or fail cleanly; what parses must format and parse again to the same rows.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "usvt/dataset/track_radar_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto rows = usvt::dataset::parse_track_radar_csv(text, "radar.csv");
  if (rows) {
    auto again = usvt::dataset::parse_track_radar_csv(usvt::dataset::format_track_radar_csv(*rows), "again");
    USVT_FUZZ_CHECK(again.has_value() && again->size() == rows->size());
    for (std::size_t k = 0; again && k < rows->size(); ++k) {
      USVT_FUZZ_CHECK((*again)[k].frame == (*rows)[k].frame && (*again)[k].id == (*rows)[k].id);
      USVT_FUZZ_CHECK((*again)[k].position_valid == (*rows)[k].position_valid);
      USVT_FUZZ_CHECK((*again)[k].world.valid == (*rows)[k].world.valid);
    }
  }
  return 0;
}
