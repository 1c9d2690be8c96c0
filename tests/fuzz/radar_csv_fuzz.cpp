// libFuzzer target: radar CSV parser. Any input must parse or fail cleanly; a parsed scan written back out
// must read back to the same points (the writer and reader agree on every value they accept).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "fuzz_common.hpp"
#include "usvt/dataset/radar_csv.hpp"

namespace {

bool same_float(float a, float b) {
  return a == b || (a != a && b != b);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  usvt::dataset::ParseReport report;
  auto scan = usvt::dataset::parse_radar_csv(text, "fuzz/000001.csv", {}, &report);
  if (!scan) return 0;
  USVT_FUZZ_CHECK(report.good_rows() == scan->points.size());

  usvt::dataset::RadarCsvWriteOptions write;
  write.label_numbering = usvt::dataset::ClassNumbering::kZeroBased;
  const std::string again_text = usvt::dataset::format_radar_csv(*scan, write);
  usvt::dataset::ParseReport again_report;
  usvt::dataset::RadarCsvReadOptions read;
  read.label_numbering = usvt::dataset::ClassNumbering::kZeroBased;
  auto again = usvt::dataset::parse_radar_csv(again_text, "fuzz/000001.csv", read, &again_report);
  USVT_FUZZ_CHECK(again.has_value());
  USVT_FUZZ_CHECK(again_report.bad_rows() == 0);
  USVT_FUZZ_CHECK(again->points.size() == scan->points.size());
  if (!scan->points.empty()) USVT_FUZZ_CHECK(again->stamp_ns == scan->stamp_ns);
  for (std::size_t i = 0; i < scan->points.size(); ++i) {
    const auto& a = scan->points[i];
    const auto& b = again->points[i];
    USVT_FUZZ_CHECK(same_float(a.range_m, b.range_m) && same_float(a.x_m, b.x_m) &&
                    same_float(a.power_db, b.power_db));
    USVT_FUZZ_CHECK(same_float(a.u_px, b.u_px) && same_float(a.comp_velocity_mps, b.comp_velocity_mps));
    USVT_FUZZ_CHECK(a.flags == b.flags);
    USVT_FUZZ_CHECK(a.label == b.label);
    USVT_FUZZ_CHECK(a.instance == b.instance);
  }
  return 0;
}
