#include "usvt/bus/cdr.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace usvt::bus {
namespace {

constexpr std::uint16_t kPidExtended = 0x3f01;
constexpr std::uint16_t kPidListEnd = 0x3f02;
constexpr std::uint16_t kPidMask = 0x3fff;

// The double nearest to the shortest decimal that reads back as `v`: 65.79f prints as 65.79, not as
// 65.79000091552734.
double shortest_decimal(float v) {
  if (!std::isfinite(v)) return static_cast<double>(v);
  char text[32];
  for (int precision = 1; precision <= 9; ++precision) {
    std::snprintf(text, sizeof(text), "%.*g", precision, static_cast<double>(v));
    const double candidate = std::strtod(text, nullptr);
    if (static_cast<float>(candidate) == v) return candidate;
  }
  return static_cast<double>(v);
}

class Decoder {
 public:
  Decoder(const std::uint8_t* body, std::size_t size, const Encapsulation& encapsulation,
          const DecodeOptions& options)
      : data_(body),
        size_(size),
        swap_(encapsulation.little_endian != host_is_little_endian()),
        xcdr2_(encapsulation.xcdr2),
        options_(options) {}

  Status decode(const Type& type, Value& out) {
    const Type& actual = strip_alias(type);
    switch (actual.kind) {
      case TypeKind::kStruct:
        return decode_struct(actual, out);
      case TypeKind::kEnum:
        return decode_enum(actual, out);
      case TypeKind::kString:
        return decode_string(actual, out);
      case TypeKind::kSequence:
        return decode_sequence(actual, out);
      case TypeKind::kArray:
        return decode_array(actual, out);
      default:
        return decode_primitive(actual.kind, out);
    }
  }

  [[nodiscard]] std::size_t position() const { return pos_; }

 private:
  static bool host_is_little_endian() {
    const std::uint16_t probe = 1;
    std::uint8_t first = 0;
    std::memcpy(&first, &probe, 1);
    return first == 1;
  }

  Status fail(const std::string& what) const {
    std::string where;
    for (const std::string& part : path_)
      where += (where.empty() || part[0] == '[' ? "" : ".") + part;
    return error(StatusCode::kParseError, "cdr: offset " + std::to_string(pos_ + 4) +
                                              (where.empty() ? "" : " (" + where + ")") + ": " + what);
  }

  void align(std::size_t n) {
    const std::size_t a = xcdr2_ && n > 4 ? 4 : n;
    pos_ = (pos_ + a - 1) / a * a;
  }

  Status need(std::size_t n) const {
    if (pos_ > size_ || size_ - pos_ < n)
      return fail("need " + std::to_string(n) + " bytes, " + std::to_string(pos_ > size_ ? 0 : size_ - pos_) +
                  " left");
    return Status::ok();
  }

  template <typename T>
  Status read(T& value) {
    align(sizeof(T));
    USVT_RETURN_IF_ERROR(need(sizeof(T)));
    std::uint8_t bytes[sizeof(T)];
    std::memcpy(bytes, data_ + pos_, sizeof(T));
    if (swap_)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i)
        std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    std::memcpy(&value, bytes, sizeof(T));
    pos_ += sizeof(T);
    return Status::ok();
  }

  Status decode_primitive(TypeKind kind, Value& out) {
    switch (kind) {
      case TypeKind::kBool: {
        std::uint8_t v = 0;
        USVT_RETURN_IF_ERROR(read(v));
        out.kind = Value::Kind::kBool;
        out.boolean = v != 0;
        return Status::ok();
      }
      case TypeKind::kChar: {
        char v = 0;
        USVT_RETURN_IF_ERROR(read(v));
        out.kind = Value::Kind::kString;
        out.text = std::string(1, v);
        return Status::ok();
      }
      case TypeKind::kByte:
      case TypeKind::kUInt8:
        return read_unsigned<std::uint8_t>(out);
      case TypeKind::kUInt16:
        return read_unsigned<std::uint16_t>(out);
      case TypeKind::kUInt32:
        return read_unsigned<std::uint32_t>(out);
      case TypeKind::kUInt64:
        return read_unsigned<std::uint64_t>(out);
      case TypeKind::kInt8:
        return read_signed<std::int8_t>(out);
      case TypeKind::kInt16:
        return read_signed<std::int16_t>(out);
      case TypeKind::kInt32:
        return read_signed<std::int32_t>(out);
      case TypeKind::kInt64:
        return read_signed<std::int64_t>(out);
      case TypeKind::kFloat32: {
        float v = 0;
        USVT_RETURN_IF_ERROR(read(v));
        out.kind = Value::Kind::kDouble;
        out.double_value = shortest_decimal(v);
        return Status::ok();
      }
      case TypeKind::kFloat64: {
        double v = 0;
        USVT_RETURN_IF_ERROR(read(v));
        out.kind = Value::Kind::kDouble;
        out.double_value = v;
        return Status::ok();
      }
      default:
        return fail(std::string("cannot decode a ") + to_string(kind));
    }
  }

  template <typename T>
  Status read_unsigned(Value& out) {
    T v = 0;
    USVT_RETURN_IF_ERROR(read(v));
    out.kind = Value::Kind::kUInt;
    out.uint_value = v;
    return Status::ok();
  }

  template <typename T>
  Status read_signed(Value& out) {
    T v = 0;
    USVT_RETURN_IF_ERROR(read(v));
    out.kind = Value::Kind::kInt;
    out.int_value = v;
    return Status::ok();
  }

  Status decode_enum(const Type& type, Value& out) {
    std::int32_t raw = 0;
    if (type.bit_bound <= 8) {
      std::uint8_t v = 0;
      USVT_RETURN_IF_ERROR(read(v));
      raw = v;
    } else if (type.bit_bound <= 16) {
      std::uint16_t v = 0;
      USVT_RETURN_IF_ERROR(read(v));
      raw = v;
    } else {
      USVT_RETURN_IF_ERROR(read(raw));
    }
    for (const Enumerator& e : type.enumerators) {
      if (e.value == raw) {
        out.kind = Value::Kind::kString;
        out.text = e.name;
        return Status::ok();
      }
    }
    out.kind = Value::Kind::kInt;  // a value this type does not name: keep the number
    out.int_value = raw;
    return Status::ok();
  }

  Status decode_string(const Type& type, Value& out) {
    std::uint32_t length = 0;
    USVT_RETURN_IF_ERROR(read(length));
    USVT_RETURN_IF_ERROR(need(length));
    std::size_t chars = length;
    if (chars > 0 && data_[pos_ + chars - 1] == '\0') --chars;
    if (type.bound != 0 && chars > type.bound)
      return fail("string of " + std::to_string(chars) + " chars exceeds bound " +
                  std::to_string(type.bound));
    out.kind = Value::Kind::kString;
    out.text.assign(reinterpret_cast<const char*>(data_ + pos_), chars);
    pos_ += length;
    return Status::ok();
  }

  Status read_dheader(std::size_t& end) {
    std::uint32_t size = 0;
    USVT_RETURN_IF_ERROR(read(size));
    USVT_RETURN_IF_ERROR(need(size));
    end = pos_ + size;
    return Status::ok();
  }

  Status decode_elements(const Type& element, std::uint64_t count, Value& out) {
    if (count > size_) return fail("element count " + std::to_string(count) + " exceeds the sample size");
    const TypeKind kind = strip_alias(element).kind;
    if (options_.octets_as_bytes && (kind == TypeKind::kByte || kind == TypeKind::kUInt8)) {
      USVT_RETURN_IF_ERROR(need(static_cast<std::size_t>(count)));
      out.kind = Value::Kind::kString;
      out.text.assign(reinterpret_cast<const char*>(data_ + pos_), static_cast<std::size_t>(count));
      pos_ += static_cast<std::size_t>(count);
      return Status::ok();
    }
    const std::size_t element_size = primitive_size(strip_alias(element).kind);
    if (element_size != 0) {
      align(element_size);
      USVT_RETURN_IF_ERROR(need(static_cast<std::size_t>(count) * element_size));
    }
    const bool summarise = options_.max_elements != 0 && count > options_.max_elements;
    const std::uint64_t keep = summarise ? options_.max_elements : count;
    Value list;
    list.kind = Value::Kind::kArray;
    list.items.reserve(static_cast<std::size_t>(keep));
    for (std::uint64_t i = 0; i < keep; ++i) {
      path_.push_back("[" + std::to_string(i) + "]");
      Value item;
      USVT_RETURN_IF_ERROR(decode(element, item));
      list.items.push_back(std::move(item));
      path_.pop_back();
    }
    if (!summarise) {
      out = std::move(list);
      return Status::ok();
    }
    if (element_size != 0) {
      pos_ += static_cast<std::size_t>(count - keep) * element_size;  // checked by need() above
    } else {
      for (std::uint64_t i = keep; i < count; ++i) {
        path_.push_back("[" + std::to_string(i) + "]");
        Value skipped;
        USVT_RETURN_IF_ERROR(decode(element, skipped));
        path_.pop_back();
      }
    }
    out.kind = Value::Kind::kObject;
    Value length;
    length.kind = Value::Kind::kUInt;
    length.uint_value = count;
    out.fields.emplace_back("length", std::move(length));
    out.fields.emplace_back("head", std::move(list));
    return Status::ok();
  }

  Status decode_sequence(const Type& type, Value& out) {
    const bool delimited = xcdr2_ && !is_primitive(strip_alias(*type.element).kind);
    std::size_t end = 0;
    if (delimited) USVT_RETURN_IF_ERROR(read_dheader(end));
    std::uint32_t count = 0;
    USVT_RETURN_IF_ERROR(read(count));
    if (type.bound != 0 && count > type.bound)
      return fail("sequence of " + std::to_string(count) + " exceeds bound " + std::to_string(type.bound));
    USVT_RETURN_IF_ERROR(decode_elements(*type.element, count, out));
    if (delimited) pos_ = end;
    return Status::ok();
  }

  Status decode_array(const Type& type, Value& out) {
    const bool delimited = xcdr2_ && !is_primitive(strip_alias(*type.element).kind);
    std::size_t end = 0;
    if (delimited) USVT_RETURN_IF_ERROR(read_dheader(end));
    std::uint64_t count = 1;
    for (std::uint32_t d : type.dimensions)
      count *= d;
    Value flat;
    USVT_RETURN_IF_ERROR(decode_elements(*type.element, count, flat));
    if (delimited) pos_ = end;
    if (type.dimensions.size() <= 1 || flat.kind != Value::Kind::kArray) {
      out = std::move(flat);
      return Status::ok();
    }
    out = reshape(flat.items, 0, type.dimensions, 0);
    return Status::ok();
  }

  static Value reshape(const std::vector<Value>& flat, std::size_t offset,
                       const std::vector<std::uint32_t>& dims, std::size_t level) {
    Value out;
    out.kind = Value::Kind::kArray;
    std::size_t stride = 1;
    for (std::size_t i = level + 1; i < dims.size(); ++i)
      stride *= dims[i];
    for (std::uint32_t i = 0; i < dims[level]; ++i) {
      if (level + 1 == dims.size())
        out.items.push_back(flat[offset + i]);
      else
        out.items.push_back(reshape(flat, offset + i * stride, dims, level + 1));
    }
    return out;
  }

  Status decode_member(const Member& member, Value& out) {
    path_.push_back(member.name);
    Status status = decode(*member.type, out);
    path_.pop_back();
    return status;
  }

  Status decode_struct(const Type& type, Value& out) {
    out.kind = Value::Kind::kObject;
    out.fields.clear();
    if (type.extensibility == Extensibility::kMutable)
      return xcdr2_ ? decode_mutable2(type, out) : decode_mutable1(type, out);
    std::size_t end = 0;
    const bool delimited = xcdr2_ && type.extensibility == Extensibility::kAppendable;
    if (delimited) USVT_RETURN_IF_ERROR(read_dheader(end));
    for (const Member& member : type.members) {
      Value value;
      if (delimited && pos_ >= end) {  // a writer with an older, shorter version of the type
        out.fields.emplace_back(member.name, std::move(value));
        continue;
      }
      if (member.optional) {
        if (!xcdr2_) return fail("optional member " + member.name + " in XCDR1 is not supported");
        std::uint8_t present = 0;
        USVT_RETURN_IF_ERROR(read(present));
        if (present == 0) {
          out.fields.emplace_back(member.name, std::move(value));
          continue;
        }
      }
      USVT_RETURN_IF_ERROR(decode_member(member, value));
      out.fields.emplace_back(member.name, std::move(value));
    }
    if (delimited) pos_ = end;  // skip members appended by a newer version
    return Status::ok();
  }

  const Member* member_by_id(const Type& type, std::uint32_t id) const {
    for (const Member& member : type.members)
      if (member.id == id) return &member;
    return nullptr;
  }

  void fill_absent(const Type& type, std::vector<std::pair<std::string, Value>>& found, Value& out) {
    for (const Member& member : type.members) {
      Value value;
      for (auto& entry : found)
        if (entry.first == member.name) value = std::move(entry.second);
      out.fields.emplace_back(member.name, std::move(value));
    }
  }

  Status decode_mutable2(const Type& type, Value& out) {
    std::size_t end = 0;
    USVT_RETURN_IF_ERROR(read_dheader(end));
    std::vector<std::pair<std::string, Value>> found;
    while (pos_ < end) {
      std::uint32_t header = 0;
      USVT_RETURN_IF_ERROR(read(header));
      const std::uint32_t length_code = (header >> 28) & 0x7u;
      const std::uint32_t id = header & 0x0fffffffu;
      std::size_t member_size = 0;
      if (length_code <= 3) {
        member_size = std::size_t{1} << length_code;
      } else {
        std::uint32_t next = 0;
        const std::size_t before = pos_;
        USVT_RETURN_IF_ERROR(read(next));
        if (length_code == 4) {
          member_size = next;
        } else {
          pos_ = before;  // NEXTINT is the member's own length field
          const std::size_t factor = length_code == 5 ? 1 : (length_code == 6 ? 4 : 8);
          member_size = 4 + factor * next;
        }
      }
      const std::size_t start = pos_;
      USVT_RETURN_IF_ERROR(need(member_size));
      if (const Member* member = member_by_id(type, id)) {
        Value value;
        USVT_RETURN_IF_ERROR(decode_member(*member, value));
        found.emplace_back(member->name, std::move(value));
      }
      pos_ = start + member_size;
    }
    pos_ = end;
    fill_absent(type, found, out);
    return Status::ok();
  }

  Status decode_mutable1(const Type& type, Value& out) {
    std::vector<std::pair<std::string, Value>> found;
    while (true) {
      std::uint16_t pid = 0;
      std::uint16_t length = 0;
      USVT_RETURN_IF_ERROR(read(pid));
      USVT_RETURN_IF_ERROR(read(length));
      if ((pid & kPidMask) == kPidListEnd) break;
      std::uint32_t id = pid & kPidMask;
      std::size_t member_size = length;
      if ((pid & kPidMask) == kPidExtended) {
        std::uint32_t extended_id = 0;
        std::uint32_t extended_size = 0;
        USVT_RETURN_IF_ERROR(read(extended_id));
        USVT_RETURN_IF_ERROR(read(extended_size));
        id = extended_id & 0x0fffffffu;
        member_size = extended_size;
      }
      const std::size_t start = pos_;
      USVT_RETURN_IF_ERROR(need(member_size));
      if (const Member* member = member_by_id(type, id)) {
        Value value;
        USVT_RETURN_IF_ERROR(decode_member(*member, value));
        found.emplace_back(member->name, std::move(value));
      }
      pos_ = start + member_size;
    }
    fill_absent(type, found, out);
    return Status::ok();
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_;
  bool xcdr2_;
  const DecodeOptions& options_;
  std::vector<std::string> path_;
};

void append_json_string(const std::string& text, std::string& out) {
  out += '"';
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof(escaped), "\\u%04x",
                        static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += escaped;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

void append_json(const Value& value, std::string& out) {
  switch (value.kind) {
    case Value::Kind::kNull:
      out += "null";
      break;
    case Value::Kind::kBool:
      out += value.boolean ? "true" : "false";
      break;
    case Value::Kind::kInt:
      out += std::to_string(value.int_value);
      break;
    case Value::Kind::kUInt:
      out += std::to_string(value.uint_value);
      break;
    case Value::Kind::kDouble: {
      if (!std::isfinite(value.double_value)) {
        out += "null";
        break;
      }
      char number[32];
      std::snprintf(number, sizeof(number), "%.17g", value.double_value);
      // Shortest text that reads back to the same double.
      for (int precision = 6; precision < 17; ++precision) {
        char shorter[32];
        std::snprintf(shorter, sizeof(shorter), "%.*g", precision, value.double_value);
        if (std::strtod(shorter, nullptr) == value.double_value) {
          std::memcpy(number, shorter, sizeof(number));
          break;
        }
      }
      out += number;
      break;
    }
    case Value::Kind::kString:
      append_json_string(value.text, out);
      break;
    case Value::Kind::kArray:
      out += '[';
      for (std::size_t i = 0; i < value.items.size(); ++i) {
        if (i > 0) out += ',';
        append_json(value.items[i], out);
      }
      out += ']';
      break;
    case Value::Kind::kObject:
      out += '{';
      for (std::size_t i = 0; i < value.fields.size(); ++i) {
        if (i > 0) out += ',';
        append_json_string(value.fields[i].first, out);
        out += ':';
        append_json(value.fields[i].second, out);
      }
      out += '}';
      break;
  }
}

}  // namespace

const Value* Value::find(const std::string& dotted_path) const {
  const Value* current = this;
  std::size_t start = 0;
  while (current != nullptr && start <= dotted_path.size()) {
    const std::size_t dot = dotted_path.find('.', start);
    const std::string part =
        dotted_path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) return nullptr;
    const Value* next = nullptr;
    const bool numeric = part.find_first_not_of("0123456789") == std::string::npos;
    if (numeric && current->kind == Kind::kObject && current->fields.size() == 2 &&
        current->fields[1].first == "head")
      current = &current->fields[1].second;  // a summarised sequence: index its head
    if (current->kind == Kind::kObject) {
      for (const auto& field : current->fields)
        if (field.first == part) next = &field.second;
    } else if (current->kind == Kind::kArray && numeric) {
      const std::size_t index = std::stoul(part);
      if (index < current->items.size()) next = &current->items[index];
    }
    current = next;
    if (dot == std::string::npos) return current;
    start = dot + 1;
  }
  return nullptr;
}

std::optional<double> Value::as_double() const {
  switch (kind) {
    case Kind::kBool:
      return boolean ? 1.0 : 0.0;
    case Kind::kInt:
      return static_cast<double>(int_value);
    case Kind::kUInt:
      return static_cast<double>(uint_value);
    case Kind::kDouble:
      return double_value;
    default:
      return std::nullopt;
  }
}

std::string to_json(const Value& value) {
  std::string out;
  append_json(value, out);
  return out;
}

Expected<Encapsulation> parse_encapsulation(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < 4)
    return error(StatusCode::kParseError,
                 "cdr: " + std::to_string(size) + " bytes, shorter than the 4-byte header");
  Encapsulation e;
  e.id = static_cast<std::uint16_t>((data[0] << 8) | data[1]);
  switch (e.id) {
    case 0x0000:
      e = {e.id, false, false, false};
      break;  // CDR_BE
    case 0x0001:
      e = {e.id, true, false, false};
      break;  // CDR_LE
    case 0x0002:
      e = {e.id, false, false, true};
      break;  // PL_CDR_BE
    case 0x0003:
      e = {e.id, true, false, true};
      break;  // PL_CDR_LE
    case 0x0006:
      e = {e.id, false, true, false};
      break;  // CDR2_BE
    case 0x0007:
      e = {e.id, true, true, false};
      break;  // CDR2_LE
    case 0x0008:
      e = {e.id, false, true, false};
      break;  // D_CDR2_BE
    case 0x0009:
      e = {e.id, true, true, false};
      break;  // D_CDR2_LE
    case 0x000a:
      e = {e.id, false, true, true};
      break;  // PL_CDR2_BE
    case 0x000b:
      e = {e.id, true, true, true};
      break;  // PL_CDR2_LE
    default: {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%04x", e.id);
      return error(StatusCode::kParseError, std::string("cdr: unknown encapsulation identifier ") + hex);
    }
  }
  return e;
}

Expected<Value> decode_cdr(const std::uint8_t* data, std::size_t size, const Type& type,
                           const DecodeOptions& options) {
  auto encapsulation = parse_encapsulation(data, size);
  if (!encapsulation) return encapsulation.status();
  Decoder decoder(data + 4, size - 4, *encapsulation, options);
  Value value;
  Status status = decoder.decode(type, value);
  if (!status) return status;
  return value;
}

}  // namespace usvt::bus
