#include "text_util.hpp"

#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "usvt/dataset/fields.hpp"

namespace usvt::dataset::detail {

Expected<std::string> read_text_file(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    return error(StatusCode::kNotFound, "cannot open '" + path + "': " + std::strerror(errno));
  }
  std::string text;
  std::array<char, 65536> buffer{};
  std::size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), file)) > 0)
    text.append(buffer.data(), got);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) return error(StatusCode::kIoError, "read error on '" + path + "'");
  return text;
}

Status write_text_file(const std::string& path, std::string_view text) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    return error(StatusCode::kIoError, "cannot create '" + path + "': " + std::strerror(errno));
  }
  const std::size_t written = text.empty() ? 0 : std::fwrite(text.data(), 1, text.size(), file);
  const bool close_failed = std::fclose(file) != 0;
  if (written != text.size() || close_failed)
    return error(StatusCode::kIoError, "write error on '" + path + "'");
  return Status::ok();
}

bool LineCursor::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t end = text_.find('\n', pos_);
  const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
  line = text_.substr(pos_, stop - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end == std::string_view::npos ? text_.size() : end + 1;
  ++line_number_;
  return true;
}

namespace {
bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
}  // namespace

std::string_view trim(std::string_view s) {
  std::size_t begin = 0;
  std::size_t end = s.size();
  while (begin < end && is_space(s[begin]))
    ++begin;
  while (end > begin && is_space(s[end - 1]))
    --end;
  return s.substr(begin, end - begin);
}

bool is_blank_or_comment(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

void split_fields(std::string_view line, char sep, std::vector<std::string_view>& fields) {
  fields.clear();
  // A plain scan: fields are short, so a memchr call per field costs more than it saves.
  const char* p = line.data();
  const char* const end = line.data() + line.size();
  const char* start = p;
  for (;; ++p) {
    if (p == end || *p == sep) {
      fields.push_back(trim(std::string_view(start, static_cast<std::size_t>(p - start))));
      if (p == end) return;
      start = p + 1;
    }
  }
}

void split_tokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  const auto is_sep = [](char c) { return is_space(c) || c == ','; };
  while (i < line.size()) {
    while (i < line.size() && is_sep(line[i]))
      ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_sep(line[i]))
      ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

namespace {

constexpr std::array<double, 23> kPow10 = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                           1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                           1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

bool lower_equals(std::string_view s, const char* word) {
  const std::size_t n = std::strlen(word);
  if (s.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::tolower(static_cast<unsigned char>(s[i])) != word[i]) return false;
  }
  return true;
}

// strtod on a bounded copy; only for text that the fast path could not take exactly.
bool parse_double_slow(std::string_view s, double& out) {
  std::array<char, 128> buffer{};
  if (s.size() >= buffer.size()) return false;
  std::memcpy(buffer.data(), s.data(), s.size());
  buffer[s.size()] = '\0';
  char* end = nullptr;
  out = std::strtod(buffer.data(), &end);
  return end == buffer.data() + s.size();
}

}  // namespace

bool parse_double(std::string_view s, double& out) {
  const char* p = s.data();
  const char* const end = s.data() + s.size();
  if (p == end) return false;
  bool negative = false;
  if (*p == '+' || *p == '-') {
    negative = *p == '-';
    ++p;
  }
  const auto is_digit = [](char c) { return static_cast<unsigned>(c - '0') < 10U; };
  // All digits go into the mantissa (it wraps past 19 digits; such numbers take the strtod path).
  std::uint64_t mantissa = 0;
  const char* const int_begin = p;
  while (p < end && is_digit(*p))
    mantissa = mantissa * 10U + static_cast<std::uint64_t>(*p++ - '0');
  std::ptrdiff_t digits = p - int_begin;
  int exponent = 0;
  if (p < end && *p == '.') {
    ++p;
    const char* const frac_begin = p;
    while (p < end && is_digit(*p))
      mantissa = mantissa * 10U + static_cast<std::uint64_t>(*p++ - '0');
    digits += p - frac_begin;
    exponent = -static_cast<int>(p - frac_begin);
  }
  if (digits == 0) {
    const std::string_view body(int_begin, static_cast<std::size_t>(end - int_begin));
    if (lower_equals(body, "nan")) {
      out = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
    if (lower_equals(body, "inf") || lower_equals(body, "infinity")) {
      out = negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      return true;
    }
    return false;
  }
  if (p < end && (*p == 'e' || *p == 'E')) {
    ++p;
    bool exp_negative = false;
    if (p < end && (*p == '+' || *p == '-')) {
      exp_negative = *p == '-';
      ++p;
    }
    if (p == end || !is_digit(*p)) return false;
    int exp_value = 0;
    while (p < end && is_digit(*p)) {
      if (exp_value < 100000) exp_value = exp_value * 10 + (*p - '0');
      ++p;
    }
    exponent += exp_negative ? -exp_value : exp_value;
  }
  if (p != end) return false;
  if (digits > 19) return parse_double_slow(s, out);
  if (mantissa == 0) {
    out = negative ? -0.0 : 0.0;
    return true;
  }
  constexpr std::uint64_t kMaxExactMantissa = std::uint64_t{1} << 53U;
  if (mantissa <= kMaxExactMantissa && exponent >= -22 && exponent <= 22) {
    double value = static_cast<double>(mantissa);
    value = exponent >= 0 ? value * kPow10[static_cast<std::size_t>(exponent)]
                          : value / kPow10[static_cast<std::size_t>(-exponent)];
    out = negative ? -value : value;
    return true;
  }
  return parse_double_slow(s, out);
}

bool parse_int64(std::string_view s, std::int64_t& out) {
  return parse_integral(s, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max(),
                        out) == IntegralStatus::kOk;
}

bool parse_int(std::string_view s, int& out) {
  std::int64_t value = 0;
  if (parse_integral(s, std::numeric_limits<int>::min(), std::numeric_limits<int>::max(), value) !=
      IntegralStatus::kOk) {
    return false;
  }
  out = static_cast<int>(value);
  return true;
}

void append_int(std::string& out, std::int64_t value) {
  std::array<char, 24> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), result.ptr);
}

void append_double(std::string& out, double value) {
  if (std::isfinite(value) && value == std::floor(value) && std::fabs(value) < 1e15) {
    append_int(out, static_cast<std::int64_t>(value));
    if (value == 0.0 && std::signbit(value)) out.insert(out.size() - 1, "-");
    return;
  }
  std::array<char, 40> buffer{};
  for (const int precision : {15, 16, 17}) {
    const int n = std::snprintf(buffer.data(), buffer.size(), "%.*g", precision, value);
    double back = 0.0;
    if (n > 0 && (!std::isfinite(value) || precision == 17 ||
                  (parse_double(std::string_view(buffer.data(), static_cast<std::size_t>(n)), back) &&
                   back == value))) {
      out.append(buffer.data(), static_cast<std::size_t>(n));
      return;
    }
  }
}

void append_float(std::string& out, float value) {
  if (std::isfinite(value) && value == std::floor(value) && std::fabs(value) < 1e7F) {
    append_int(out, static_cast<std::int64_t>(value));
    if (value == 0.0F && std::signbit(value)) out.insert(out.size() - 1, "-");
    return;
  }
  // Fast path: the fewest decimals d such that round(|v| 10^d) / 10^d reads back as v. parse_double computes
  // mantissa / 10^d the same way, so the reader gets exactly this float back.
  const double magnitude = std::fabs(static_cast<double>(value));
  if (std::isfinite(magnitude) && magnitude >= 1e-5 && magnitude < 1e7) {
    for (std::size_t decimals = 1; decimals <= 16; ++decimals) {
      const double scaled = magnitude * kPow10[decimals];
      if (scaled >= 1e15) break;
      const auto mantissa = static_cast<std::uint64_t>(std::llround(scaled));
      if (static_cast<float>(static_cast<double>(mantissa) / kPow10[decimals]) != std::fabs(value)) continue;
      std::array<char, 24> digits{};
      const auto result = std::to_chars(digits.data(), digits.data() + digits.size(), mantissa);
      std::string_view text(digits.data(), static_cast<std::size_t>(result.ptr - digits.data()));
      if (std::signbit(value)) out += '-';
      if (text.size() <= decimals) {
        out += "0.";
        out.append(decimals - text.size(), '0');
        out += text;
      } else {
        out += text.substr(0, text.size() - decimals);
        out += '.';
        out += text.substr(text.size() - decimals);
      }
      while (out.back() == '0')
        out.pop_back();  // "1.50" -> "1.5"; the integral case was handled above
      if (out.back() == '.') out.pop_back();
      return;
    }
  }
  std::array<char, 32> buffer{};
  for (const int precision : {7, 9}) {
    const int n = std::snprintf(buffer.data(), buffer.size(), "%.*g", precision, static_cast<double>(value));
    double back = 0.0;
    if (n > 0 && (!std::isfinite(value) || precision == 9 ||
                  (parse_double(std::string_view(buffer.data(), static_cast<std::size_t>(n)), back) &&
                   static_cast<float>(back) == value))) {
      out.append(buffer.data(), static_cast<std::size_t>(n));
      return;
    }
  }
}

std::string normalize_column_name(std::string_view name) {
  std::string_view t = trim(name);
  // UTF-8 byte order mark at the start of a file's first column.
  if (t.size() >= 3 && t.substr(0, 3) == "\xEF\xBB\xBF") t = trim(t.substr(3));
  if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front()) {
    t = trim(t.substr(1, t.size() - 2));
  }
  std::string out;
  out.reserve(t.size());
  for (const char c : t) {
    if (c == ' ' || c == '(' || c == '[') break;
    out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return out;
}

bool is_index_column_name(const std::string& normalized) {
  return normalized.empty() || normalized == "unnamed:" || normalized == "index";
}

std::uint32_t frame_from_file_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string_view file = std::string_view(path).substr(slash == std::string::npos ? 0 : slash + 1);
  const std::size_t dot = file.find('.');
  const std::string_view stem = file.substr(0, dot);
  if (stem.empty() || stem.size() > 9) return 0;
  std::uint32_t frame = 0;
  for (const char c : stem) {
    if (c < '0' || c > '9') return 0;
    frame = frame * 10U + static_cast<std::uint32_t>(c - '0');
  }
  return frame;
}

std::string location(const std::string& source, std::size_t line) {
  return source + ":" + std::to_string(line);
}

}  // namespace usvt::dataset::detail

namespace usvt::dataset::detail {

Expected<std::vector<int>> resolve_header(std::string_view header_line, const std::vector<ColumnSpec>& specs,
                                          const std::string& source, std::size_t line, ReportSink& sink) {
  std::vector<std::string_view> names;
  split_fields(header_line, ',', names);
  std::vector<int> roles(names.size(), -1);
  std::vector<bool> found(specs.size(), false);
  for (std::size_t column = 0; column < names.size(); ++column) {
    const std::string name = normalize_column_name(names[column]);
    if (is_index_column_name(name)) continue;
    int role = -1;
    for (std::size_t s = 0; s < specs.size(); ++s) {
      if (name == specs[s].name || (specs[s].alias != nullptr && name == specs[s].alias)) {
        role = static_cast<int>(s);
        break;
      }
    }
    if (role < 0) {
      sink.get().add_warning(sink.source(), line,
                             "unknown column '" + std::string(names[column]) + "' ignored");
      continue;
    }
    if (found[static_cast<std::size_t>(role)]) {
      sink.get().add_warning(sink.source(), line,
                             "duplicate column '" + std::string(names[column]) + "' ignored");
      continue;
    }
    found[static_cast<std::size_t>(role)] = true;
    roles[column] = role;
  }
  for (std::size_t s = 0; s < specs.size(); ++s) {
    if (specs[s].required && !found[s]) {
      return error(StatusCode::kParseError,
                   location(source, line) + ": missing required column '" + specs[s].name + "'");
    }
  }
  return roles;
}

void drop_trailing_empty(std::vector<std::string_view>& fields, std::size_t columns) {
  while (fields.size() > columns && fields.back().empty())
    fields.pop_back();
}

}  // namespace usvt::dataset::detail
