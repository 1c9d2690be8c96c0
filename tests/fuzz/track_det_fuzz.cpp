// libFuzzer target: usvt-track's offline det.txt reader, with the class from the 11th field and from a
// --class-column. Any input must be read without crashing; every row is either used or refused with one
// "det.txt:line: why" message, and the rows used are in range (frame >= 1, score in [0, 1], finite box, a
// class the tracker knows).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "det_file.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const int class_column : {0, 8}) {
    const usvt::track::DetFile file = usvt::track::parse_det(text, "det.txt", class_column);
    USVT_FUZZ_CHECK(file.problems.size() == file.refused);
    for (const std::string& problem : file.problems)
      USVT_FUZZ_CHECK(problem.rfind("det.txt:", 0) == 0);
    USVT_FUZZ_CHECK(file.duplicates <= file.rows);
    USVT_FUZZ_CHECK((file.duplicates == 0) == file.first_duplicate.empty());
    std::size_t rows = 0;
    for (const auto& [frame, detections] : file.frames) {
      USVT_FUZZ_CHECK(frame >= 1 && frame <= file.last_frame);
      for (const usvt::Detection& d : detections) {
        USVT_FUZZ_CHECK(d.score >= 0.0 && d.score <= 1.0);
        USVT_FUZZ_CHECK(std::isfinite(d.box.left) && std::isfinite(d.box.top) && std::isfinite(d.box.width) &&
                        std::isfinite(d.box.height));
        USVT_FUZZ_CHECK(d.class_id >= 0);
        if (class_column == 0) USVT_FUZZ_CHECK(d.class_id <= 2);
      }
      rows += detections.size();
    }
    USVT_FUZZ_CHECK(rows == file.rows);
  }
  return 0;
}
