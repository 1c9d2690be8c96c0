// libFuzzer target: calibration parsers, WaterScenes text and YAML, on the same input. Any input must parse
// or fail cleanly; a parsed calibration written back out must read back to the same matrices.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "usvt/dataset/calibration_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto txt = usvt::dataset::parse_calibration_txt(text, "calib/000001.txt");
  if (txt) {
    auto again =
        usvt::dataset::parse_calibration_txt(usvt::dataset::format_calibration_txt(*txt), "again.txt");
    USVT_FUZZ_CHECK(again.has_value());
    USVT_FUZZ_CHECK(again->camera_matrix == txt->camera_matrix);
    USVT_FUZZ_CHECK(again->radar_to_camera == txt->radar_to_camera);
  }
  auto yaml = usvt::dataset::parse_calibration_yaml(text, "calib/s.yaml");
  if (yaml) {
    auto again =
        usvt::dataset::parse_calibration_yaml(usvt::dataset::format_calibration_yaml(*yaml), "again.yaml");
    USVT_FUZZ_CHECK(again.has_value());
    USVT_FUZZ_CHECK(again->camera_matrix == yaml->camera_matrix && again->distortion == yaml->distortion);
    USVT_FUZZ_CHECK(again->radar_to_camera == yaml->radar_to_camera);
    USVT_FUZZ_CHECK(again->image_width_px == yaml->image_width_px &&
                    again->image_height_px == yaml->image_height_px);
    USVT_FUZZ_CHECK(again->radar_time_offset_ns == yaml->radar_time_offset_ns);
  }
  return 0;
}
