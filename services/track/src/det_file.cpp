#include "det_file.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <limits>
#include <string_view>
#include <unordered_map>

#include "usvt/dataset/fields.hpp"
#include "usvt/dataset/mot_rows.hpp"

namespace usvt::track {

namespace {

using dataset::MotLine;

constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
constexpr std::size_t kConfColumn = 6;        // 0-based: the 7th field
constexpr std::size_t kFileClassColumn = 10;  // 0-based: the 11th field, one-based classes

// The class of a row: from `class_column` (zero-based ids) or the one-based 11th field.
bool row_class(const MotLine& line, int class_column, int& cls, std::string& why) {
  cls = 0;
  if (class_column > 0) {
    const auto k = static_cast<std::size_t>(class_column);
    if (k > line.fields.size()) {
      why = "no field " + std::to_string(k) + " (--class-column)";
      return false;
    }
    return dataset::mot_integer(line, k - 1, "class", 0, kIntMax, cls, why);
  }
  if (line.fields.size() <= kFileClassColumn) return true;
  int file_class = -1;
  if (!dataset::mot_integer(line, kFileClassColumn, "class", -1, 3, file_class, why)) return false;
  if (file_class == 0) {
    why = dataset::column_label("class", kFileClassColumn + 1) + ": 0 is not a class (one-based: 1-3, or -1)";
    return false;
  }
  cls = file_class > 0 ? file_class - 1 : 0;
  return true;
}

// One data row into (frame, detection); false with `why` for a row that cannot be used.
bool parse_row(const MotLine& line, int class_column, std::uint32_t& frame, Detection& d, std::string& why) {
  if (!dataset::mot_has_fields(line, kConfColumn + 1, why)) {
    why += " (frame,id,x,y,w,h,conf)";
    return false;
  }
  dataset::MotHead head;
  double score = 0.0;
  if (!dataset::read_mot_head(line, head, why) || !dataset::mot_number(line, kConfColumn, "conf", score, why))
    return false;
  if (score < 0.0 || score > 1.0) {
    why = dataset::column_label("conf", kConfColumn + 1) + ": score " +
          std::string(line.fields[kConfColumn]) + " is outside [0, 1]";
    return false;
  }
  if (!row_class(line, class_column, d.class_id, why)) return false;
  frame = head.frame;
  d.box = head.box;
  d.score = score;
  return true;
}

}  // namespace

DetFile parse_det(std::string_view text, const std::string& source, int class_column) {
  DetFile file;
  std::unordered_map<std::string_view, std::size_t> seen;  // row text -> first line
  dataset::MotLineReader reader(text);
  MotLine line;
  std::string why;
  while (reader.next(line)) {
    std::uint32_t frame = 0;
    Detection d;
    if (!parse_row(line, class_column, frame, d, why)) {
      ++file.refused;
      file.problems.push_back(source + ":" + std::to_string(line.number) + ": " + why);
      continue;
    }
    const auto [first, inserted] = seen.emplace(line.text, line.number);
    if (!inserted && file.duplicates++ == 0) {
      file.first_duplicate =
          source + ":" + std::to_string(line.number) + " repeats line " + std::to_string(first->second);
    }
    file.frames[frame].push_back(d);
    file.last_frame = std::max(file.last_frame, frame);
    ++file.rows;
  }
  return file;
}

Expected<DetFile> read_det_file(const std::string& path, int class_column) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return error(StatusCode::kNotFound, "cannot open detections '" + path + "'");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) return error(StatusCode::kIoError, "cannot read detections '" + path + "'");
  return parse_det(text, path, class_column);
}

}  // namespace usvt::track
