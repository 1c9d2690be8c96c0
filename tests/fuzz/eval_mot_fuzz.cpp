// libFuzzer target: usvt-eval's MOT reader (gt, tracker and detection files, read the way TrackEval reads
// them) and its seqLength reader. Any input must parse or fail cleanly with a "file:line: what" message; a
// parsed file must be self-consistent (one frame per 1..seqLength, parallel columns, rows counted once,
// finite boxes, gt ids unique per frame).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_common.hpp"
#include "usvt/eval/mot_input.hpp"

namespace {

void check_file(const usvt::eval::MotFile& file, int seq_length, usvt::eval::MotFileKind kind,
                std::size_t text_lines) {
  USVT_FUZZ_CHECK(file.frames.size() == static_cast<std::size_t>(seq_length));
  std::size_t rows = 0;
  for (const usvt::eval::MotFrame& frame : file.frames) {
    const std::size_t n = frame.ids.size();
    USVT_FUZZ_CHECK(frame.classes.size() == n && frame.boxes.size() == n && frame.lines.size() == n);
    USVT_FUZZ_CHECK(frame.zero_marked.size() == n || frame.zero_marked.empty());
    USVT_FUZZ_CHECK(frame.confidences.size() == n || frame.confidences.empty());
    for (std::size_t i = 0; i < n; ++i) {
      const usvt::BoxTlwh& b = frame.boxes[i];
      USVT_FUZZ_CHECK(std::isfinite(b.left) && std::isfinite(b.top) && std::isfinite(b.width) &&
                      std::isfinite(b.height));
      USVT_FUZZ_CHECK(frame.lines[i] >= 1 && static_cast<std::size_t>(frame.lines[i]) <= text_lines);
      if (kind != usvt::eval::MotFileKind::kDetection) USVT_FUZZ_CHECK(frame.ids[i] >= 0);
    }
    if (kind == usvt::eval::MotFileKind::kGroundTruth) {
      std::vector<int> ids = frame.ids;
      std::sort(ids.begin(), ids.end());
      USVT_FUZZ_CHECK(std::adjacent_find(ids.begin(), ids.end()) == ids.end());
    }
    rows += n;
  }
  USVT_FUZZ_CHECK(rows == file.rows);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using usvt::eval::MotFileKind;
  if (size == 0) return 0;
  // The first byte picks seqLength (1..256), the rest is the file.
  const int seq_length = static_cast<int>(data[0]) + 1;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::size_t text_lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  for (const MotFileKind kind : {MotFileKind::kGroundTruth, MotFileKind::kTracker, MotFileKind::kDetection}) {
    auto file = usvt::eval::parse_mot_file(text, "seq/gt.txt", seq_length, kind);
    if (file) {
      check_file(*file, seq_length, kind, text_lines);
    } else {
      USVT_FUZZ_CHECK(file.status().message().rfind("seq/gt.txt", 0) == 0);
    }
  }
  auto length = usvt::eval::parse_seq_length(text, "seqinfo.ini");
  if (length) {
    USVT_FUZZ_CHECK(*length >= 0);
  } else {
    USVT_FUZZ_CHECK(length.status().message().find("seqinfo.ini") != std::string::npos);
  }
  return 0;
}
