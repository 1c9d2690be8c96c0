#pragma once
// Little-endian encoding and bounds-checked decoding of MCAP primitive fields (internal).

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "usvt/mcap/format.hpp"

namespace usvt::mcap::detail {

class ByteSink {
 public:
  explicit ByteSink(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void raw(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    out_.insert(out_.end(), p, p + size);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void string_map(const StringMap& m) {
    std::vector<std::uint8_t> body;
    ByteSink inner(body);
    for (const auto& [k, v] : m) {
      inner.str(k);
      inner.str(v);
    }
    u32(static_cast<std::uint32_t>(body.size()));
    raw(body.data(), body.size());
  }
  // Starts a record; returns the position of its length field for end_record().
  std::size_t begin_record(Opcode op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = out_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t length_at) {
    const std::uint64_t length = out_.size() - length_at - 8;
    for (int i = 0; i < 8; ++i)
      out_[length_at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
  }
  [[nodiscard]] std::size_t size() const { return out_.size(); }

 private:
  void put(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i)
      out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& out_;
};

// Reads fields from a bounded buffer; every getter returns false (and reads nothing) past the end.
class ByteSource {
 public:
  ByteSource(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  [[nodiscard]] std::size_t pos() const { return pos_; }
  [[nodiscard]] std::size_t remaining() const { return size_ - pos_; }
  [[nodiscard]] const std::uint8_t* here() const { return data_ + pos_; }
  bool skip(std::size_t n) {
    if (remaining() < n) return false;
    pos_ += n;
    return true;
  }
  bool u8(std::uint8_t& v) { return get(v, 1); }
  bool u16(std::uint16_t& v) { return get(v, 2); }
  bool u32(std::uint32_t& v) { return get(v, 4); }
  bool u64(std::uint64_t& v) { return get(v, 8); }
  bool str(std::string& s) {
    std::uint32_t n = 0;
    if (!u32(n) || remaining() < n) return false;
    s.assign(reinterpret_cast<const char*>(here()), n);
    pos_ += n;
    return true;
  }
  bool string_map(StringMap& m) {
    std::uint32_t n = 0;
    if (!u32(n) || remaining() < n) return false;
    ByteSource inner(here(), n);
    pos_ += n;
    while (inner.remaining() > 0) {
      std::string k, v;
      if (!inner.str(k) || !inner.str(v)) return false;
      m[k] = v;
    }
    return true;
  }

 private:
  template <typename T>
  bool get(T& v, int bytes) {
    if (remaining() < static_cast<std::size_t>(bytes)) return false;
    std::uint64_t acc = 0;
    for (int i = 0; i < bytes; ++i)
      acc |= static_cast<std::uint64_t>(data_[pos_ + static_cast<std::size_t>(i)]) << (8 * i);
    v = static_cast<T>(acc);
    pos_ += static_cast<std::size_t>(bytes);
    return true;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// Record bodies shared by writer and reader.
void encode_schema(ByteSink& out, const Schema& s);
void encode_channel(ByteSink& out, const Channel& c);
void encode_message(ByteSink& out, std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                    std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);
void encode_metadata(ByteSink& out, const Metadata& m);
bool decode_schema(ByteSource& in, Schema& s);
bool decode_channel(ByteSource& in, Channel& c);
bool decode_message(ByteSource& in, Message& m);
bool decode_metadata(ByteSource& in, Metadata& m);
bool decode_chunk_index(ByteSource& in, ChunkIndex& c);
bool decode_statistics(ByteSource& in, Statistics& s);

}  // namespace usvt::mcap::detail
