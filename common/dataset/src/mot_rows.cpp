#include "usvt/dataset/mot_rows.hpp"

#include <cmath>
#include <limits>

#include "text_util.hpp"
#include "usvt/dataset/fields.hpp"

namespace usvt::dataset {

bool MotLineReader::next(MotLine& line) {
  detail::LineCursor cursor(text_.substr(pos_));
  std::string_view text;
  while (cursor.next(text)) {
    if (detail::is_blank_or_comment(text)) continue;
    line.number = number_ + cursor.line_number();
    line.text = text;
    number_ = line.number;
    pos_ += cursor.position();
    if (text.find(',') != std::string_view::npos) {
      detail::split_fields(text, ',', line.fields);
    } else {
      detail::split_tokens(text, line.fields);  // no comma: runs of white space separate
    }
    while (!line.fields.empty() && line.fields.back().empty())
      line.fields.pop_back();
    return true;
  }
  pos_ = text_.size();
  return false;
}

bool mot_has_fields(const MotLine& line, std::size_t min, std::string& why) {
  if (line.fields.size() >= min) return true;
  why = "expected at least " + std::to_string(min) + " fields, got " + std::to_string(line.fields.size());
  return false;
}

bool mot_number(const MotLine& line, std::size_t index, const char* name, double& out, std::string& why) {
  const std::string_view text = line.fields[index];
  if (!detail::parse_double(text, out)) {
    why = column_label(name, index + 1) + ": '" + std::string(text) + "' is not a number";
    return false;
  }
  if (!std::isfinite(out)) {
    why = column_label(name, index + 1) + ": non-finite value '" + std::string(text) + "'";
    return false;
  }
  return true;
}

bool mot_integer(const MotLine& line, std::size_t index, const char* name, std::int64_t min, std::int64_t max,
                 int& out, std::string& why) {
  return read_integral(line.fields[index], IntegralColumn{name, index + 1, min, max}, out, why);
}

bool read_mot_head(const MotLine& line, MotHead& head, std::string& why) {
  constexpr std::int64_t kIntMin = std::numeric_limits<int>::min();
  constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
  int frame = 0;
  if (!mot_integer(line, kMotFrameColumn, "frame", 1, kIntMax, frame, why)) return false;
  head.frame = static_cast<std::uint32_t>(frame);
  if (!mot_integer(line, kMotIdColumn, "id", kIntMin, kIntMax, head.id, why)) return false;
  return mot_number(line, kMotBoxColumn, "bb_left", head.box.left, why) &&
         mot_number(line, kMotBoxColumn + 1, "bb_top", head.box.top, why) &&
         mot_number(line, kMotBoxColumn + 2, "bb_width", head.box.width, why) &&
         mot_number(line, kMotBoxColumn + 3, "bb_height", head.box.height, why);
}

}  // namespace usvt::dataset
