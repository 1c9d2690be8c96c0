#include "usvt/foxglove/json.hpp"

#include <cmath>
#include <cstdio>

namespace usvt::foxglove {

void JsonWriter::separate() {
  if (!first_) out_ += ',';
  first_ = false;
}

JsonWriter& JsonWriter::begin_object() {
  separate();
  out_ += '{';
  first_ = true;
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  out_ += '}';
  first_ = false;
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  separate();
  out_ += '[';
  first_ = true;
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  out_ += ']';
  first_ = false;
  return *this;
}

JsonWriter& JsonWriter::key(const char* name) {
  separate();
  out_ += '"';
  out_ += name;
  out_ += "\":";
  first_ = true;  // the value follows without a comma
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  separate();
  if (!std::isfinite(v)) {
    out_ += "null";
    return *this;
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  out_ += buf;
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::value(std::uint64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::value(bool v) {
  separate();
  out_ += v ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::value(const std::string& v) {
  separate();
  out_ += '"';
  for (const char c : v) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out_ += '\\';
      out_ += c;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", u);
      out_ += buf;
    } else {
      out_ += c;
    }
  }
  out_ += '"';
  return *this;
}

JsonWriter& JsonWriter::base64(const void* data, std::size_t size) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  separate();
  const auto* in = static_cast<const unsigned char*>(data);
  out_.reserve(out_.size() + 4 * ((size + 2) / 3) + 2);
  out_ += '"';
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t n = std::uint32_t{in[i]} << 16 | std::uint32_t{in[i + 1]} << 8 | in[i + 2];
    out_ += kAlphabet[(n >> 18) & 63];
    out_ += kAlphabet[(n >> 12) & 63];
    out_ += kAlphabet[(n >> 6) & 63];
    out_ += kAlphabet[n & 63];
  }
  if (i < size) {
    const bool two = i + 1 < size;
    const std::uint32_t n = std::uint32_t{in[i]} << 16 | (two ? std::uint32_t{in[i + 1]} << 8 : 0u);
    out_ += kAlphabet[(n >> 18) & 63];
    out_ += kAlphabet[(n >> 12) & 63];
    out_ += two ? kAlphabet[(n >> 6) & 63] : '=';
    out_ += '=';
  }
  out_ += '"';
  return *this;
}

void write_time(JsonWriter& w, const char* key, std::int64_t ns) {
  const std::int64_t t = ns < 0 ? 0 : ns;
  w.key(key).begin_object();
  w.key("sec").value(static_cast<std::int64_t>(t / 1000000000));
  w.key("nsec").value(static_cast<std::int64_t>(t % 1000000000));
  w.end_object();
}

}  // namespace usvt::foxglove
