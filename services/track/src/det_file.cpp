#include "det_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "usvt/dataset/fields.hpp"

namespace usvt::track {

namespace {

using dataset::IntegralColumn;

constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream ss(line);
  while (std::getline(ss, field, ','))
    fields.push_back(field);
  return fields;
}

bool parse_double(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return false;
  while (*end == ' ' || *end == '\t' || *end == '\r')
    ++end;
  return *end == '\0' && std::isfinite(out);
}

bool number(const std::vector<std::string>& f, std::size_t k, const char* name, double& out,
            std::string& why) {
  if (parse_double(f[k], out)) return true;
  why = dataset::column_label(name, k + 1) + ": '" + f[k] + "' is not a number";
  return false;
}

// The class of a row: from `class_column` (zero-based ids) or the one-based 11th field.
bool row_class(const std::vector<std::string>& f, int class_column, int& cls, std::string& why) {
  cls = 0;
  if (class_column > 0) {
    const auto k = static_cast<std::size_t>(class_column);
    if (k > f.size()) {
      why = "no field " + std::to_string(k) + " (--class-column)";
      return false;
    }
    return dataset::read_integral(f[k - 1], IntegralColumn{"class", k, 0, kIntMax}, cls, why);
  }
  if (f.size() <= 10) return true;
  int file_class = -1;
  if (!dataset::read_integral(f[10], IntegralColumn{"class", 11, -1, 3}, file_class, why)) return false;
  if (file_class == 0) {
    why = dataset::column_label("class", 11) + ": 0 is not a class (one-based: 1-3, or -1)";
    return false;
  }
  cls = file_class > 0 ? file_class - 1 : 0;
  return true;
}

// One data row into (frame, detection); false with `why` for a row that cannot be used.
bool parse_row(const std::string& line, int class_column, std::uint32_t& frame, Detection& d,
               std::string& why) {
  const std::vector<std::string> f = split_fields(line);
  if (f.size() < 7) {
    why = std::to_string(f.size()) + " fields, need at least 7 (frame,id,x,y,w,h,conf)";
    return false;
  }
  int frame_value = 0;
  if (!dataset::read_integral(f[0], IntegralColumn{"frame", 1, 1, kIntMax}, frame_value, why)) return false;
  double v[7] = {};
  static const char* const kNames[7] = {"frame", "id", "bb_left", "bb_top", "bb_width", "bb_height", "conf"};
  for (std::size_t k = 1; k < 7; ++k)
    if (!number(f, k, kNames[k], v[k], why)) return false;
  if (v[6] < 0.0 || v[6] > 1.0) {
    why = dataset::column_label("conf", 7) + ": score " + f[6] + " is outside [0, 1]";
    return false;
  }
  if (!row_class(f, class_column, d.class_id, why)) return false;
  frame = static_cast<std::uint32_t>(frame_value);
  d.box = {v[2], v[3], v[4], v[5]};
  d.score = v[6];
  return true;
}

bool is_data_line(const std::string& line) {
  const auto first = line.find_first_not_of(" \t");
  return first != std::string::npos && line[first] != '#';
}

}  // namespace

DetFile parse_det(std::istream& in, const std::string& source, int class_column) {
  DetFile file;
  std::unordered_map<std::string, std::size_t> seen;  // row text -> first line
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!is_data_line(line)) continue;
    std::uint32_t frame = 0;
    Detection d;
    std::string why;
    if (!parse_row(line, class_column, frame, d, why)) {
      ++file.refused;
      file.problems.push_back(source + ":" + std::to_string(line_no) + ": " + why);
      continue;
    }
    const auto [first, inserted] = seen.emplace(line, line_no);
    if (!inserted && file.duplicates++ == 0) {
      file.first_duplicate =
          source + ":" + std::to_string(line_no) + " repeats line " + std::to_string(first->second);
    }
    file.frames[frame].push_back(d);
    file.last_frame = std::max(file.last_frame, frame);
    ++file.rows;
  }
  return file;
}

Expected<DetFile> read_det_file(const std::string& path, int class_column) {
  std::ifstream in(path);
  if (!in) return error(StatusCode::kNotFound, "cannot open detections '" + path + "'");
  return parse_det(in, path, class_column);
}

}  // namespace usvt::track
