#pragma once
// Internal text helpers of usvt::dataset: whole-file I/O, line iteration, field splitting and fast number
// parsing (no iostreams per field, no locale-dependent conversions on the fast path).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "usvt/common/log.hpp"
#include "usvt/common/status.hpp"
#include "usvt/dataset/parse_report.hpp"

namespace usvt::dataset::detail {

// kNotFound "cannot open '<path>'" when the file cannot be opened, kIoError on a read failure.
Expected<std::string> read_text_file(const std::string& path);
// kIoError naming the path when the file cannot be written.
Status write_text_file(const std::string& path, std::string_view text);

// Yields lines without their '\n' / "\r\n", numbered from 1.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {}
  // False at the end of the text.
  bool next(std::string_view& line);
  [[nodiscard]] std::size_t line_number() const { return line_number_; }
  // Offset in the text of the line after the one last yielded.
  [[nodiscard]] std::size_t position() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
};

std::string_view trim(std::string_view s);
// True for lines that hold nothing but spaces, or start with '#'.
bool is_blank_or_comment(std::string_view line);
// Splits on `sep`, trimming each field. The vector is reused.
void split_fields(std::string_view line, char sep, std::vector<std::string_view>& fields);
// Splits on runs of spaces, tabs and commas.
void split_tokens(std::string_view line, std::vector<std::string_view>& tokens);

// Decimal number ("12", "-3.5", "1e-3", ".5", "nan", "inf"). False for anything else, including empty text
// and trailing garbage. Exact for up to 19 significant digits with |exponent| <= 22 (fast path), strtod
// otherwise.
bool parse_double(std::string_view s, double& out);
// Integer, also accepting an integral decimal such as "3.0" (as pandas writes integer columns holding NaN);
// parse_integral of usvt/dataset/fields.hpp over the type's whole range.
bool parse_int64(std::string_view s, std::int64_t& out);
bool parse_int(std::string_view s, int& out);

// Shortest "%.{15,16,17}g" text that reads back to the same double; integers without a decimal point.
void append_double(std::string& out, double value);
// Shortest of "%.7g" / "%.9g" that reads back to the same float.
void append_float(std::string& out, float value);
void append_int(std::string& out, std::int64_t value);

// Column name as matched by the header rules: trimmed, quotes removed, lower case, cut at the first ' ', '('
// or '['.
std::string normalize_column_name(std::string_view name);
// Empty name, "unnamed: N" (pandas) or "index".
bool is_index_column_name(const std::string& normalized);
// Digits of a "NNNNNN.<ext>" file name at the end of `path`; 0 when there are none.
std::uint32_t frame_from_file_name(const std::string& path);

std::string location(const std::string& source, std::size_t line);  // "source:line"

// Collects skipped rows into the caller's report, or into a local one that is logged when the caller gave
// none.
class ReportSink {
 public:
  ReportSink(ParseReport* report, std::string source) : report_(report), source_(std::move(source)) {}
  ReportSink(const ReportSink&) = delete;
  ReportSink& operator=(const ReportSink&) = delete;
  ~ReportSink() {
    if (report_ == nullptr && !local_.clean()) ::usvt::log::get().warn("{}", local_.summary());
  }
  ParseReport& get() { return report_ != nullptr ? *report_ : local_; }
  void bad(std::size_t line, const std::string& what) { get().add_bad(source_, line, what); }
  void good(std::size_t rows) { get().add_good(source_, rows); }
  void warn(std::size_t line, const std::string& what) { get().add_warning(source_, line, what); }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  ParseReport* report_;
  ParseReport local_;
  std::string source_;
};

// A CSV column a reader knows: canonical name, optional alias, whether the file must have it.
struct ColumnSpec {
  const char* name;
  const char* alias;
  bool required;
};
// Maps every column of the header line to an index into `specs` (-1: index or unknown column, ignored; one
// warning per unknown name). kParseError "source:line: missing required column 'x'" when one is absent.
Expected<std::vector<int>> resolve_header(std::string_view header_line, const std::vector<ColumnSpec>& specs,
                                          const std::string& source, std::size_t line, ReportSink& sink);
// Drops trailing empty fields beyond `columns` (a trailing comma).
void drop_trailing_empty(std::vector<std::string_view>& fields, std::size_t columns);

}  // namespace usvt::dataset::detail
