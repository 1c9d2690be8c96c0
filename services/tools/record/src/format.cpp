#include "usvt/mcap/format.hpp"

#include <array>

#include "bytes.hpp"

#ifdef USVT_MCAP_HAVE_ZSTD
#include <zstd.h>
#endif
#ifdef USVT_MCAP_HAVE_LZ4
#include <lz4frame.h>
#endif

namespace usvt::mcap {

const char* to_string(Compression compression) {
  switch (compression) {
    case Compression::kNone:
      return "";
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
  }
  return "";
}

Expected<Compression> parse_compression(const std::string& name) {
  if (name.empty() || name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  return error(StatusCode::kInvalidArgument, "unknown compression '" + name + "' (none, zstd, lz4)");
}

bool compression_available(Compression compression) {
  switch (compression) {
    case Compression::kNone:
      return true;
    case Compression::kZstd:
#ifdef USVT_MCAP_HAVE_ZSTD
      return true;
#else
      return false;
#endif
    case Compression::kLz4:
#ifdef USVT_MCAP_HAVE_LZ4
      return true;
#else
      return false;
#endif
  }
  return false;
}

namespace {
std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k)
      c = (c & 1U) ? (0xEDB88320U ^ (c >> 1)) : (c >> 1);
    table[i] = c;
  }
  return table;
}
}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t previous) {
  static const std::array<std::uint32_t, 256> table = make_crc_table();
  std::uint32_t c = previous ^ 0xFFFFFFFFU;
  for (std::size_t i = 0; i < size; ++i)
    c = table[(c ^ data[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

Status compress(Compression compression, const std::uint8_t* input, std::size_t size,
                std::vector<std::uint8_t>& output) {
  switch (compression) {
    case Compression::kNone:
      output.assign(input, input + size);
      return Status::ok();
    case Compression::kZstd: {
#ifdef USVT_MCAP_HAVE_ZSTD
      output.resize(ZSTD_compressBound(size));
      const std::size_t n = ZSTD_compress(output.data(), output.size(), input, size, 1);
      if (ZSTD_isError(n)) return error(StatusCode::kInternal, std::string("zstd: ") + ZSTD_getErrorName(n));
      output.resize(n);
      return Status::ok();
#else
      break;
#endif
    }
    case Compression::kLz4: {
#ifdef USVT_MCAP_HAVE_LZ4
      output.resize(LZ4F_compressFrameBound(size, nullptr));
      const std::size_t n = LZ4F_compressFrame(output.data(), output.size(), input, size, nullptr);
      if (LZ4F_isError(n)) return error(StatusCode::kInternal, std::string("lz4: ") + LZ4F_getErrorName(n));
      output.resize(n);
      return Status::ok();
#else
      break;
#endif
    }
  }
  return error(StatusCode::kUnsupported,
               std::string("compression '") + to_string(compression) + "' not built into this usvt");
}

Status decompress(Compression compression, const std::uint8_t* input, std::size_t size,
                  std::uint64_t uncompressed_size, std::vector<std::uint8_t>& output) {
  switch (compression) {
    case Compression::kNone:
      if (size != uncompressed_size) {
        return error(StatusCode::kParseError, "uncompressed chunk of " + std::to_string(size) +
                                                  " bytes declares " + std::to_string(uncompressed_size));
      }
      output.assign(input, input + size);
      return Status::ok();
    case Compression::kZstd: {
#ifdef USVT_MCAP_HAVE_ZSTD
      output.resize(uncompressed_size);
      const std::size_t n = ZSTD_decompress(output.data(), output.size(), input, size);
      if (ZSTD_isError(n))
        return error(StatusCode::kParseError, std::string("zstd: ") + ZSTD_getErrorName(n));
      if (n != uncompressed_size) return error(StatusCode::kParseError, "zstd: decompressed size mismatch");
      return Status::ok();
#else
      break;
#endif
    }
    case Compression::kLz4: {
#ifdef USVT_MCAP_HAVE_LZ4
      LZ4F_dctx* ctx = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
        return error(StatusCode::kInternal, "lz4: cannot create a decompression context");
      }
      output.resize(uncompressed_size);
      std::size_t out_size = output.size();
      std::size_t in_size = size;
      const std::size_t rc = LZ4F_decompress(ctx, output.data(), &out_size, input, &in_size, nullptr);
      LZ4F_freeDecompressionContext(ctx);
      if (LZ4F_isError(rc))
        return error(StatusCode::kParseError, std::string("lz4: ") + LZ4F_getErrorName(rc));
      if (out_size != uncompressed_size)
        return error(StatusCode::kParseError, "lz4: decompressed size mismatch");
      return Status::ok();
#else
      break;
#endif
    }
  }
  return error(StatusCode::kUnsupported,
               std::string("compression '") + to_string(compression) + "' not built into this usvt");
}

namespace detail {

void encode_schema(ByteSink& out, const Schema& s) {
  out.u16(s.id);
  out.str(s.name);
  out.str(s.encoding);
  out.str(s.data);  // bytes with a uint32 length prefix, same layout as a string
}

void encode_channel(ByteSink& out, const Channel& c) {
  out.u16(c.id);
  out.u16(c.schema_id);
  out.str(c.topic);
  out.str(c.message_encoding);
  out.string_map(c.metadata);
}

void encode_message(ByteSink& out, std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                    std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  out.u16(channel_id);
  out.u32(sequence);
  out.u64(log_time);
  out.u64(publish_time);
  out.raw(data, size);
}

void encode_metadata(ByteSink& out, const Metadata& m) {
  out.str(m.name);
  out.string_map(m.entries);
}

bool decode_schema(ByteSource& in, Schema& s) {
  return in.u16(s.id) && in.str(s.name) && in.str(s.encoding) && in.str(s.data);
}

bool decode_channel(ByteSource& in, Channel& c) {
  return in.u16(c.id) && in.u16(c.schema_id) && in.str(c.topic) && in.str(c.message_encoding) &&
         in.string_map(c.metadata);
}

bool decode_message(ByteSource& in, Message& m) {
  if (!(in.u16(m.channel_id) && in.u32(m.sequence) && in.u64(m.log_time) && in.u64(m.publish_time)))
    return false;
  m.data.assign(in.here(), in.here() + in.remaining());
  return in.skip(in.remaining());
}

bool decode_metadata(ByteSource& in, Metadata& m) {
  return in.str(m.name) && in.string_map(m.entries);
}

bool decode_chunk_index(ByteSource& in, ChunkIndex& c) {
  if (!(in.u64(c.message_start_time) && in.u64(c.message_end_time) && in.u64(c.chunk_start_offset) &&
        in.u64(c.chunk_length))) {
    return false;
  }
  std::uint32_t map_bytes = 0;
  if (!in.u32(map_bytes) || in.remaining() < map_bytes) return false;
  ByteSource map(in.here(), map_bytes);
  in.skip(map_bytes);
  while (map.remaining() > 0) {
    std::uint16_t channel = 0;
    std::uint64_t offset = 0;
    if (!map.u16(channel) || !map.u64(offset)) return false;
    c.message_index_offsets[channel] = offset;
  }
  return in.u64(c.message_index_length) && in.str(c.compression) && in.u64(c.compressed_size) &&
         in.u64(c.uncompressed_size);
}

bool decode_statistics(ByteSource& in, Statistics& s) {
  if (!(in.u64(s.message_count) && in.u16(s.schema_count) && in.u32(s.channel_count) &&
        in.u32(s.attachment_count) && in.u32(s.metadata_count) && in.u32(s.chunk_count) &&
        in.u64(s.message_start_time) && in.u64(s.message_end_time))) {
    return false;
  }
  std::uint32_t map_bytes = 0;
  if (!in.u32(map_bytes) || in.remaining() < map_bytes) return false;
  ByteSource map(in.here(), map_bytes);
  in.skip(map_bytes);
  while (map.remaining() > 0) {
    std::uint16_t channel = 0;
    std::uint64_t count = 0;
    if (!map.u16(channel) || !map.u64(count)) return false;
    s.channel_message_counts[channel] = count;
  }
  return true;
}

}  // namespace detail
}  // namespace usvt::mcap
