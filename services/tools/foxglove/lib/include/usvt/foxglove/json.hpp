#pragma once
// A small JSON text builder for the Foxglove messages (objects, arrays, numbers, strings, base64 bytes).

#include <cstddef>
#include <cstdint>
#include <string>

namespace usvt::foxglove {

// Appends JSON text; the caller nests begin/end calls correctly (commas are inserted here).
class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(const char* name);
  JsonWriter& value(double v);  // non-finite as null (JSON has no NaN)
  JsonWriter& value(std::int64_t v);
  JsonWriter& value(std::uint64_t v);
  JsonWriter& value(int v) { return value(static_cast<std::int64_t>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(const std::string& v);
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  // `size` bytes as a base64 string (RFC 4648, with padding): how Foxglove's JSON encoding carries bytes.
  JsonWriter& base64(const void* data, std::size_t size);

  [[nodiscard]] const std::string& text() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  void separate();
  std::string out_;
  bool first_ = true;  // no comma before the next element
};

// {"sec": s, "nsec": n} of a time in ns since the epoch (Foxglove's Timestamp; negative times clamp to 0).
void write_time(JsonWriter& w, const char* key, std::int64_t ns);

}  // namespace usvt::foxglove
