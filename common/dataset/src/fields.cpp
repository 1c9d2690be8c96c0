#include "usvt/dataset/fields.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "text_util.hpp"

namespace usvt::dataset {

namespace {

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// A plain integer: optional sign, digits only. kOutOfRange when it does not fit 64 bits.
bool plain_integer(std::string_view s, std::int64_t& out, bool& overflow) {
  const char* begin = s.data();
  const char* const end = s.data() + s.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end || (*begin != '-' && !is_digit(*begin))) return false;
  if (*begin == '-' && s.front() == '+') return false;  // "+-3"
  const auto result = std::from_chars(begin, end, out);
  if (result.ptr != end) return false;
  overflow = result.ec == std::errc::result_out_of_range;
  return result.ec == std::errc() || overflow;
}

// Whether a decimal "[+-]digits[.digits][(e|E)[+-]digits]", as parse_double accepts it, has no non-zero digit
// below the units place once the exponent is applied.
bool decimal_is_integral(std::string_view s) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  const std::size_t int_begin = i;
  while (i < s.size() && is_digit(s[i]))
    ++i;
  const std::string_view int_digits = s.substr(int_begin, i - int_begin);
  std::string_view frac_digits;
  if (i < s.size() && s[i] == '.') {
    const std::size_t frac_begin = ++i;
    while (i < s.size() && is_digit(s[i]))
      ++i;
    frac_digits = s.substr(frac_begin, i - frac_begin);
  }
  long exponent = 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    const bool negative = i < s.size() && s[i] == '-';
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    for (; i < s.size() && is_digit(s[i]); ++i) {
      if (exponent < 1000000) exponent = exponent * 10 + (s[i] - '0');
    }
    if (negative) exponent = -exponent;
  }
  // Digit k of int_digits + frac_digits is below the units place when k >= int size + exponent.
  const long total = static_cast<long>(int_digits.size() + frac_digits.size());
  const long first_fractional = static_cast<long>(int_digits.size()) + exponent;
  for (long k = first_fractional < 0 ? 0 : first_fractional; k < total; ++k) {
    const auto index = static_cast<std::size_t>(k);
    const char digit = index < int_digits.size() ? int_digits[index] : frac_digits[index - int_digits.size()];
    if (digit != '0') return false;
  }
  return true;
}

IntegralStatus in_range(std::int64_t value, std::int64_t min, std::int64_t max, std::int64_t& out) {
  if (value < min || value > max) return IntegralStatus::kOutOfRange;
  out = value;
  return IntegralStatus::kOk;
}

}  // namespace

IntegralStatus parse_integral(std::string_view text, std::int64_t min, std::int64_t max, std::int64_t& out) {
  std::int64_t value = 0;
  bool overflow = false;
  if (plain_integer(text, value, overflow)) {
    return overflow ? IntegralStatus::kOutOfRange : in_range(value, min, max, out);
  }
  double number = 0.0;
  if (!detail::parse_double(text, number)) return IntegralStatus::kNotNumber;
  if (!std::isfinite(number) || !decimal_is_integral(text)) return IntegralStatus::kNotIntegral;
  // Beyond +-9.2e18 the value may not fit 64 bits; no column accepts such values.
  if (number < -9.2e18 || number > 9.2e18) return IntegralStatus::kOutOfRange;
  return in_range(static_cast<std::int64_t>(number), min, max, out);
}

std::string column_label(std::string_view name, std::size_t column) {
  return std::string(name) + " (column " + std::to_string(column) + ")";
}

bool read_integral(std::string_view text, const IntegralColumn& column, std::int64_t& out, std::string& why) {
  const IntegralStatus status = parse_integral(text, column.min, column.max, out);
  if (status == IntegralStatus::kOk) return true;
  why = column_label(column.name, column.column) + ": '" + std::string(text) + "' ";
  switch (status) {
    case IntegralStatus::kNotNumber:
      why += "is not a number";
      break;
    case IntegralStatus::kNotIntegral:
      why += "is not an integer";
      break;
    default:
      why += "is out of range " + std::to_string(column.min) + ".." + std::to_string(column.max);
      break;
  }
  return false;
}

bool read_integral(std::string_view text, const IntegralColumn& column, int& out, std::string& why) {
  std::int64_t value = 0;
  IntegralColumn clamped = column;
  clamped.min = std::max<std::int64_t>(column.min, std::numeric_limits<int>::min());
  clamped.max = std::min<std::int64_t>(column.max, std::numeric_limits<int>::max());
  if (!read_integral(text, clamped, value, why)) return false;
  out = static_cast<int>(value);
  return true;
}

}  // namespace usvt::dataset
