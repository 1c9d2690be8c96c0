#pragma once
// The one reader of MOT-challenge text rows (gt.txt, det.txt, tracker results): lines, fields and the numbers
// in them. Every MOT reader of the tree is built on it: usvt::dataset's gt/det/results readers (mot.hpp,
// hence usvt-run's file detector, usvt-bench, usvt-calib, usvt-viz), usvt::eval's TrackEval-style reader
// (usvt-eval) and usvt-track's offline det.txt reader. Each keeps only its own policy on top: which columns
// it needs and reads, their ranges, and what a bad row does (skipped and reported, or the whole file
// refused).
//
// Lines end with "\n" or "\r\n". Blank lines and lines whose first non-space character is '#' hold no data.
// Fields are separated by commas; a line without a comma by runs of spaces or tabs (as TrackEval also reads
// MOT files). Spaces around a field are dropped, and so are empty fields at the end of a line (a trailing
// comma). Number columns take decimal text ("12", "-3.5", "1e-3", ".5"; no hex, no locale) and must be
// finite. Integer columns (frame, id, flags, classes) follow the rule of fields.hpp: integral decimals as
// float writers give them ("1.0", "1.000000", "1e0") are integers, anything else ("1.5") and values outside
// the column's range are refused, never truncated or wrapped.
//
// The field readers return false with `why` naming the column and the text, for the caller to prefix with
// "file:line: " (detail of the wording in the functions below).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "usvt/types/geometry.hpp"

namespace usvt::dataset {

// One data line of a MOT text.
struct MotLine {
  std::size_t number = 0;                // 1-based line number in the text
  std::string_view text;                 // the line without its line end
  std::vector<std::string_view> fields;  // views into `text`, trimmed, trailing empty fields dropped
};

// Yields the data lines of a MOT text in order. The text must outlive the lines.
class MotLineReader {
 public:
  explicit MotLineReader(std::string_view text) : text_(text) {}
  // False at the end of the text. `line` is reused (its field vector keeps its capacity).
  bool next(MotLine& line);

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

// Columns of the six fields every MOT row begins with (0-based).
inline constexpr std::size_t kMotFrameColumn = 0;
inline constexpr std::size_t kMotIdColumn = 1;
inline constexpr std::size_t kMotBoxColumn = 2;  // bb_left; bb_top, bb_width, bb_height follow
inline constexpr std::size_t kMotHeadFields = 6;

// At least `min` fields; else "expected at least 7 fields, got 6".
bool mot_has_fields(const MotLine& line, std::size_t min, std::string& why);

// Field `index` (0-based, < fields.size()) as a finite number:
//   "bb_top (column 4): 'x' is not a number", "conf (column 7): non-finite value 'nan'".
bool mot_number(const MotLine& line, std::size_t index, const char* name, double& out, std::string& why);

// Field `index` as an integer in [min, max] (clamped to int): the messages of read_integral (fields.hpp),
//   "frame (column 1): '1.5' is not an integer", "... '4294967297' is out of range 1..2147483647".
bool mot_integer(const MotLine& line, std::size_t index, const char* name, std::int64_t min, std::int64_t max,
                 int& out, std::string& why);

// The first six columns: frame (an integer in 1..2147483647), id (any int) and the box (finite numbers; no
// sign check). The line must have at least kMotHeadFields fields.
struct MotHead {
  std::uint32_t frame = 0;
  int id = 0;
  BoxTlwh box;
};
bool read_mot_head(const MotLine& line, MotHead& head, std::string& why);

}  // namespace usvt::dataset
