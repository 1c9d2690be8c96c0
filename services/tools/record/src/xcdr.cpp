#include "usvt/record/xcdr.hpp"

#include <cstdio>
#include <string>

namespace usvt::record {

namespace {

constexpr std::size_t kHeaderSize = 4;
constexpr std::uint8_t kPaddingMask = 0x03;

bool transcodable(const bus::Type& type, int depth) {
  if (depth > 64) return false;  // resolve_type refuses recursive types; a guard all the same
  const bus::Type& t = bus::strip_alias(type);
  switch (t.kind) {
    case bus::TypeKind::kStruct:
      if (t.extensibility == bus::Extensibility::kMutable) return false;
      for (const bus::Member& m : t.members)
        if (m.optional || !m.type || !transcodable(*m.type, depth + 1)) return false;
      return true;
    case bus::TypeKind::kSequence:
    case bus::TypeKind::kArray:
      return t.element && transcodable(*t.element, depth + 1);
    case bus::TypeKind::kAlias:
      return false;  // strip_alias left an alias without target
    default:
      return true;
  }
}

// One pass over the input in its version, writing the output in the other (or the same) version.
class Transcoder {
 public:
  Transcoder(const std::uint8_t* body, std::size_t size, bool little_endian, bool in_xcdr2, bool out_xcdr2)
      : in_(body), size_(size), little_(little_endian), in2_(in_xcdr2), out2_(out_xcdr2) {}

  Status run(const bus::Type& type) { return value(type); }

  // The bytes left after the top-level value: at most the 3 padding bytes of the header's options.
  [[nodiscard]] std::size_t remaining() const { return size_ - pos_; }
  [[nodiscard]] std::size_t position() const { return pos_; }
  std::vector<std::uint8_t>& output() { return out_; }

 private:
  Status fail(const std::string& what) const {
    return error(StatusCode::kParseError, "xcdr: offset " + std::to_string(pos_ + kHeaderSize) + ": " + what);
  }

  static std::size_t aligned(std::size_t at, std::size_t n, bool xcdr2) {
    const std::size_t a = xcdr2 && n > 4 ? 4 : n;
    return (at + a - 1) / a * a;
  }

  Status align_in(std::size_t n) {
    pos_ = aligned(pos_, n, in2_);
    if (pos_ > size_) return fail("alignment runs past the end");
    return Status::ok();
  }

  void align_out(std::size_t n) { out_.resize(aligned(out_.size(), n, out2_), 0); }

  Status need(std::size_t n) const {
    if (size_ - pos_ < n)
      return fail("need " + std::to_string(n) + " bytes, " + std::to_string(size_ - pos_) + " left");
    return Status::ok();
  }

  Status read_u32(std::uint32_t& v) {
    USVT_RETURN_IF_ERROR(align_in(4));
    USVT_RETURN_IF_ERROR(need(4));
    const std::uint8_t* p = in_ + pos_;
    v = little_ ? (std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
                   std::uint32_t{p[3]} << 24)
                : (std::uint32_t{p[3]} | std::uint32_t{p[2]} << 8 | std::uint32_t{p[1]} << 16 |
                   std::uint32_t{p[0]} << 24);
    pos_ += 4;
    return Status::ok();
  }

  void put_u32_at(std::size_t at, std::uint32_t v) {
    for (std::size_t i = 0; i < 4; ++i) {
      const std::size_t shift = 8 * (little_ ? i : 3 - i);
      out_[at + i] = static_cast<std::uint8_t>((v >> shift) & 0xffu);
    }
  }

  void write_u32(std::uint32_t v) {
    align_out(4);
    out_.resize(out_.size() + 4);
    put_u32_at(out_.size() - 4, v);
  }

  // `count` values of `size` bytes each, copied as they are (same endianness on both sides).
  Status copy(std::size_t size, std::uint64_t count) {
    if (count == 0) return Status::ok();
    USVT_RETURN_IF_ERROR(align_in(size));
    if (count > (size_ - pos_) / size)
      return fail(std::to_string(count) + " values of " + std::to_string(size) + " bytes do not fit");
    const std::size_t n = static_cast<std::size_t>(count) * size;
    align_out(size);
    out_.insert(out_.end(), in_ + pos_, in_ + pos_ + n);
    pos_ += n;
    return Status::ok();
  }

  // A DHEADER of the input: where the delimited object ends.
  Status open_in(bool delimited, std::size_t& end) {
    end = 0;
    if (!delimited || !in2_) return Status::ok();
    std::uint32_t length = 0;
    USVT_RETURN_IF_ERROR(read_u32(length));
    USVT_RETURN_IF_ERROR(need(length));
    end = pos_ + length;
    return Status::ok();
  }

  Status close_in(bool delimited, std::size_t end) {
    if (!delimited || !in2_ || pos_ == end) return Status::ok();
    return fail(pos_ < end ? "the delimited object holds " + std::to_string(end - pos_) +
                                 " bytes more than this version of the type (a newer writer?)"
                           : "the object runs past its DHEADER length");
  }

  // A DHEADER of the output: reserved here, filled in by close_out.
  std::size_t open_out(bool delimited) {
    if (!delimited || !out2_) return 0;
    write_u32(0);
    return out_.size();
  }

  void close_out(bool delimited, std::size_t body_start) {
    if (!delimited || !out2_) return;
    put_u32_at(body_start - 4, static_cast<std::uint32_t>(out_.size() - body_start));
  }

  Status value(const bus::Type& type) {
    const bus::Type& t = bus::strip_alias(type);
    switch (t.kind) {
      case bus::TypeKind::kStruct:
        return structure(t);
      case bus::TypeKind::kSequence:
        return collection(t, true);
      case bus::TypeKind::kArray:
        return collection(t, false);
      case bus::TypeKind::kString:
        return string(t);
      case bus::TypeKind::kEnum:
        return copy(t.bit_bound <= 8 ? 1 : (t.bit_bound <= 16 ? 2 : 4), 1);
      default: {
        const std::size_t size = bus::primitive_size(t.kind);
        if (size == 0) return error(StatusCode::kUnsupported, std::string("xcdr: ") + bus::to_string(t.kind));
        return copy(size, 1);
      }
    }
  }

  Status structure(const bus::Type& t) {
    const bool delimited = t.extensibility == bus::Extensibility::kAppendable;
    std::size_t end = 0;
    USVT_RETURN_IF_ERROR(open_in(delimited, end));
    const std::size_t body = open_out(delimited);
    for (const bus::Member& m : t.members) {
      if (delimited && in2_ && pos_ >= end)
        return fail("struct " + t.name + " ends before member " + m.name + " (an older writer?)");
      USVT_RETURN_IF_ERROR(value(*m.type));
    }
    USVT_RETURN_IF_ERROR(close_in(delimited, end));
    close_out(delimited, body);
    return Status::ok();
  }

  Status collection(const bus::Type& t, bool sequence) {
    const bus::Type& element = bus::strip_alias(*t.element);
    const bool delimited = !bus::is_primitive(element.kind);
    std::size_t end = 0;
    USVT_RETURN_IF_ERROR(open_in(delimited, end));
    const std::size_t body = open_out(delimited);
    std::uint64_t count = 1;
    if (sequence) {
      std::uint32_t n = 0;
      USVT_RETURN_IF_ERROR(read_u32(n));
      if (t.bound != 0 && n > t.bound)
        return fail("sequence of " + std::to_string(n) + " exceeds bound " + std::to_string(t.bound));
      write_u32(n);
      count = n;
    } else {
      for (const std::uint32_t d : t.dimensions)
        count *= d;
    }
    USVT_RETURN_IF_ERROR(elements(element, count));
    USVT_RETURN_IF_ERROR(close_in(delimited, end));
    close_out(delimited, body);
    return Status::ok();
  }

  Status elements(const bus::Type& element, std::uint64_t count) {
    const std::size_t size = bus::primitive_size(element.kind);
    if (size != 0) return copy(size, count);
    if (count > size_ - pos_) return fail("element count " + std::to_string(count) + " exceeds the sample");
    for (std::uint64_t i = 0; i < count; ++i)
      USVT_RETURN_IF_ERROR(value(element));
    return Status::ok();
  }

  Status string(const bus::Type& t) {
    std::uint32_t length = 0;
    USVT_RETURN_IF_ERROR(read_u32(length));
    USVT_RETURN_IF_ERROR(need(length));
    if (t.bound != 0 && length > t.bound + 1)
      return fail("string of " + std::to_string(length) + " bytes exceeds bound " + std::to_string(t.bound));
    write_u32(length);
    out_.insert(out_.end(), in_ + pos_, in_ + pos_ + length);
    pos_ += length;
    return Status::ok();
  }

  const std::uint8_t* in_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool little_;
  bool in2_;
  bool out2_;
  std::vector<std::uint8_t> out_;
};

bool top_level_appendable(const bus::Type& type) {
  const bus::Type& t = bus::strip_alias(type);
  return t.kind == bus::TypeKind::kStruct && t.extensibility == bus::Extensibility::kAppendable;
}

std::uint16_t output_identifier(const bus::Type& type, CdrVersion target, bool little) {
  if (target == CdrVersion::kXcdr1) return little ? 0x0001 : 0x0000;
  return top_level_appendable(type) ? (little ? 0x0009 : 0x0008) : (little ? 0x0007 : 0x0006);
}

}  // namespace

bool can_transcode(const bus::Type& type) {
  return transcodable(type, 0);
}

Expected<CdrVersion> cdr_version(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < kHeaderSize)
    return error(StatusCode::kParseError, "xcdr: sample shorter than its 4-byte encapsulation header");
  const unsigned id = static_cast<unsigned>(data[0]) << 8 | data[1];
  switch (id) {
    case 0x0000:
    case 0x0001:
      return CdrVersion::kXcdr1;
    case 0x0006:
    case 0x0007:
    case 0x0008:
    case 0x0009:
      return CdrVersion::kXcdr2;
    case 0x0002:
    case 0x0003:
    case 0x000a:
    case 0x000b:
      return error(StatusCode::kUnsupported, "xcdr: parameter-list encapsulation");
    default: {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%04x", id);
      return error(StatusCode::kParseError, std::string("xcdr: unknown encapsulation identifier ") + hex);
    }
  }
}

Expected<std::vector<std::uint8_t>> transcode_cdr(const std::uint8_t* data, std::size_t size,
                                                  const bus::Type& type, CdrVersion target) {
  const auto version = cdr_version(data, size);
  if (!version) return version.status();
  if (*version == target) return std::vector<std::uint8_t>(data, data + size);
  if (!can_transcode(type))
    return error(StatusCode::kUnsupported, "xcdr: type " + type.name + " is mutable or has optional members");
  const bool little = (data[1] & 0x01) != 0;
  Transcoder t(data + kHeaderSize, size - kHeaderSize, little, *version == CdrVersion::kXcdr2,
               target == CdrVersion::kXcdr2);
  USVT_RETURN_IF_ERROR(t.run(type));
  if (t.remaining() > kPaddingMask)
    return error(StatusCode::kParseError, "xcdr: " + std::to_string(t.remaining()) +
                                              " bytes after the sample at offset " +
                                              std::to_string(t.position() + kHeaderSize));
  std::vector<std::uint8_t>& body = t.output();
  const std::size_t padding = (4 - body.size() % 4) % 4;
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderSize + body.size() + padding);
  const std::uint16_t id = output_identifier(type, target, little);
  out.push_back(static_cast<std::uint8_t>(id >> 8));
  out.push_back(static_cast<std::uint8_t>(id & 0xffu));
  out.push_back(0);
  out.push_back(static_cast<std::uint8_t>(padding));
  out.insert(out.end(), body.begin(), body.end());
  out.resize(out.size() + padding, 0);
  return out;
}

}  // namespace usvt::record
