// libFuzzer target: MOT gt/det/results rows. Any input must parse or fail cleanly; parsed rows written back
// out must read back to the same rows. The row reader under every MOT reader (mot_rows.hpp) yields lines in
// order, each inside the text and without its line end, with trimmed fields inside the line and no empty
// field at the end.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/mot_rows.hpp"

namespace {

bool inside(std::string_view part, std::string_view whole) {
  return part.data() >= whole.data() && part.data() + part.size() <= whole.data() + whole.size();
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

void check_lines(std::string_view text) {
  const auto line_count = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  usvt::dataset::MotLineReader reader(text);
  usvt::dataset::MotLine line;
  std::size_t last = 0;
  while (reader.next(line)) {
    USVT_FUZZ_CHECK(line.number > last && line.number <= line_count);
    last = line.number;
    USVT_FUZZ_CHECK(inside(line.text, text) && line.text.find('\n') == std::string_view::npos);
    USVT_FUZZ_CHECK(line.fields.empty() || !line.fields.back().empty());
    for (const std::string_view field : line.fields) {
      USVT_FUZZ_CHECK(inside(field, line.text));
      USVT_FUZZ_CHECK(field.empty() || (!is_space(field.front()) && !is_space(field.back())));
    }
  }
  USVT_FUZZ_CHECK(!reader.next(line));
}

bool same_box(const usvt::BoxTlwh& a, const usvt::BoxTlwh& b) {
  return a.left == b.left && a.top == b.top && a.width == b.width && a.height == b.height;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using usvt::dataset::ClassNumbering;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  usvt::dataset::ParseReport report;
  check_lines(text);

  auto gt = usvt::dataset::parse_gt(text, "gt.txt", ClassNumbering::kAuto, &report);
  USVT_FUZZ_CHECK(gt.has_value());  // MOT files have no fatal errors: every problem is a skipped row
  auto gt_again = usvt::dataset::parse_gt(usvt::dataset::format_gt(gt->rows, gt->numbering), "gt.txt",
                                          gt->numbering, &report);
  USVT_FUZZ_CHECK(gt_again.has_value() && gt_again->rows.size() == gt->rows.size());
  for (std::size_t i = 0; i < gt->rows.size(); ++i) {
    const auto& a = gt->rows[i];
    const auto& b = gt_again->rows[i];
    USVT_FUZZ_CHECK(a.frame == b.frame && a.id == b.id && same_box(a.box, b.box) && a.active == b.active &&
                    a.class_id == b.class_id && a.visibility == b.visibility);
  }

  auto det = usvt::dataset::parse_det(text, "det.txt", &report);
  USVT_FUZZ_CHECK(det.has_value());
  auto det_again = usvt::dataset::parse_det(usvt::dataset::format_det(det->rows), "det.txt", &report);
  USVT_FUZZ_CHECK(det_again.has_value() && det_again->rows.size() == det->rows.size());
  for (std::size_t i = 0; i < det->rows.size(); ++i) {
    const auto& a = det->rows[i];
    const auto& b = det_again->rows[i];
    USVT_FUZZ_CHECK(a.frame == b.frame && same_box(a.box, b.box) && a.confidence == b.confidence &&
                    a.x == b.x && a.y == b.y && a.z == b.z);
  }

  auto tracks = usvt::dataset::parse_tracks(text, "res.txt", ClassNumbering::kZeroBased, &report);
  USVT_FUZZ_CHECK(tracks.has_value());
  auto tracks_again =
      usvt::dataset::parse_tracks(usvt::dataset::format_tracks(tracks->rows, ClassNumbering::kZeroBased),
                                  "res.txt", ClassNumbering::kZeroBased, &report);
  USVT_FUZZ_CHECK(tracks_again.has_value() && tracks_again->rows.size() == tracks->rows.size());
  for (std::size_t i = 0; i < tracks->rows.size(); ++i) {
    const auto& a = tracks->rows[i];
    const auto& b = tracks_again->rows[i];
    USVT_FUZZ_CHECK(a.frame == b.frame && a.id == b.id && same_box(a.box, b.box) && a.score == b.score &&
                    a.class_id == b.class_id);
  }
  return 0;
}
