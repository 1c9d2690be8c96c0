#pragma once
// A CDR decoder driven by a type tree (types.hpp): XCDR1 (plain and parameter-list) and XCDR2 (plain,
// delimited, parameter-list), either endianness, into a JSON-like value.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "usvt/bus/types.hpp"
#include "usvt/common/status.hpp"

namespace usvt::bus {

struct Value {
  enum class Kind { kNull, kBool, kInt, kUInt, kDouble, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  std::int64_t int_value = 0;
  std::uint64_t uint_value = 0;
  double double_value = 0.0;
  std::string text;                                   // strings, enum literal names
  std::vector<Value> items;                           // arrays
  std::vector<std::pair<std::string, Value>> fields;  // objects, in declaration order

  // "a.b.c": the member of nested objects; a numeric component indexes an array. Null if absent.
  [[nodiscard]] const Value* find(const std::string& dotted_path) const;
  // Numbers (and booleans) as double; nullopt for other kinds.
  [[nodiscard]] std::optional<double> as_double() const;
};

// One line of JSON (strings escaped, non-finite floats as null).
[[nodiscard]] std::string to_json(const Value& value);

struct Encapsulation {
  std::uint16_t id = 0;  // RTPS representation identifier (0x0001 CDR_LE, 0x0007 CDR2_LE, ...)
  bool little_endian = true;
  bool xcdr2 = false;
  bool parameter_list = false;  // PL_CDR / PL_CDR2
};
// Reads the 4-byte header. kParseError for short input or an unknown identifier.
[[nodiscard]] Expected<Encapsulation> parse_encapsulation(const std::uint8_t* data, std::size_t size);

struct DecodeOptions {
  // Sequences and arrays longer than this become {"length": n, "head": [first elements]}; 0: never.
  std::size_t max_elements = 32;
  // Sequences and arrays of octet/uint8 become one kString value holding the raw bytes (binary payloads such
  // as JPEG images), whatever max_elements says.
  bool octets_as_bytes = false;
};

// Decodes one serialized sample (header included) of `type`. kParseError naming the byte offset and the
// member path when the bytes do not fit the type (truncated, bad length, bound exceeded).
[[nodiscard]] Expected<Value> decode_cdr(const std::uint8_t* data, std::size_t size, const Type& type,
                                         const DecodeOptions& options = {});

}  // namespace usvt::bus
