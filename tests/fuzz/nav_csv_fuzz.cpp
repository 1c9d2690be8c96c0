// libFuzzer target: GPS and IMU CSV parsers on the same input. Any input must parse or fail cleanly, and the
// rows counted good must be the rows returned.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "usvt/dataset/nav_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  usvt::dataset::ParseReport gps_report;
  auto gps = usvt::dataset::parse_gps_csv(text, "gps.csv", &gps_report);
  if (gps) {
    USVT_FUZZ_CHECK(gps_report.good_rows() == gps->size());
    auto again = usvt::dataset::parse_gps_csv(usvt::dataset::format_gps_csv(*gps), "gps.csv", &gps_report);
    USVT_FUZZ_CHECK(again.has_value() && again->size() == gps->size());
  }
  usvt::dataset::ParseReport imu_report;
  auto imu = usvt::dataset::parse_imu_csv(text, "imu.csv", &imu_report);
  if (imu) {
    USVT_FUZZ_CHECK(imu_report.good_rows() == imu->size());
    auto again = usvt::dataset::parse_imu_csv(usvt::dataset::format_imu_csv(*imu), "imu.csv", &imu_report);
    USVT_FUZZ_CHECK(again.has_value() && again->size() == imu->size());
  }
  return 0;
}
