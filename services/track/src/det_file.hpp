#pragma once
// usvt-track's offline input: a MOT det.txt (frame,id,x,y,w,h,conf[,x,y,z,class]) read into detections per
// frame, with usvt::dataset's MOT row reader (usvt/dataset/mot_rows.hpp: lines, fields, numbers, integer
// columns such as "1.000000"). A row that cannot be used is refused with the reason and its file:line: fewer
// than 7 fields, a frame that is not an integer in 1..2147483647 (4294967297 never wraps to 1), an id that is
// not an integer, a field that is not a finite number, a score outside [0, 1], a class that is not 1-3 or -1.
// Exact duplicate rows are kept (the file is tracked as given) and counted, with the first one's line.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::track {

struct DetFile {
  std::map<std::uint32_t, std::vector<Detection>> frames;
  std::uint32_t last_frame = 0;
  std::size_t rows = 0;               // rows read into `frames`
  std::size_t refused = 0;            // rows not used; one message each in `problems`
  std::vector<std::string> problems;  // "det.txt:12: frame (column 1): '4294967297' is out of range ..."
  std::size_t duplicates = 0;         // rows equal to an earlier row (also in `rows`)
  std::string first_duplicate;        // "det.txt:9 repeats line 4"
};

// `class_column`: 1-based field holding a zero-based class id; 0: the 11th field when present (one-based
// ship 1 / boat 2 / vessel 3, -1 none), else class 0. `source` names the input in messages.
DetFile parse_det(std::string_view text, const std::string& source, int class_column);
// kNotFound when the file cannot be opened.
Expected<DetFile> read_det_file(const std::string& path, int class_column);

}  // namespace usvt::track
