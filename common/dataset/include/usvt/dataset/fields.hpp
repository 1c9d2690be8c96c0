#pragma once
// Integral fields of text tables: the frame, id, class and flag columns of MOT files. Every MOT reader uses
// these through the MOT row reader (mot_rows.hpp: usvt::dataset's gt/det/results readers, usvt-eval's
// TrackEval-style reader, usvt-track's det.txt reader), so the same text is accepted or refused by each of
// them.
//
// Accepted: plain integers ("12", "-1", "+3", "007") and integral decimals as float writers give integer
// columns ("1.0", "1.000000" as BoxMOT writes, "1e0", "2.5e1"; pandas for integer columns holding NaN).
// Integrality is decided on the decimal text, exactly ("1.0000000000000001" is not an integer). Refused:
// anything else, non-integral values ("1.5"), and values outside the column's range (so that a frame of
// 4294967297 never wraps to 1).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace usvt::dataset {

enum class IntegralStatus { kOk, kNotNumber, kNotIntegral, kOutOfRange };

// Classifies `text`; `out` is set only on kOk (value within [min, max]).
IntegralStatus parse_integral(std::string_view text, std::int64_t min, std::int64_t max, std::int64_t& out);

// A column read as an integer: its name and 1-based position (for messages) and the accepted range.
struct IntegralColumn {
  const char* name;
  std::size_t column;
  std::int64_t min;
  std::int64_t max;
};

// "frame (column 1)": how messages name a column.
std::string column_label(std::string_view name, std::size_t column);

// Reads one integral field. False with `why` set otherwise, naming the column and the text:
//   "frame (column 1): '1.5' is not an integer"
//   "frame (column 1): 'x' is not a number"
//   "frame (column 1): '4294967297' is out of range 1..2147483647"
bool read_integral(std::string_view text, const IntegralColumn& column, std::int64_t& out, std::string& why);
// The same into an int; the column's range must lie within int.
bool read_integral(std::string_view text, const IntegralColumn& column, int& out, std::string& why);

}  // namespace usvt::dataset
