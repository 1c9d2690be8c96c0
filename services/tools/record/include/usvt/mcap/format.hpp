#pragma once
// The MCAP container format (mcap.dev/spec): record types, compression, CRC32. No DDS in here.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::mcap {

// 0x89 "MCAP0\r\n": the first and last eight bytes of every file.
inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
inline constexpr std::size_t kMagicSize = 8;
// Opcode (1 byte) + record length (8 bytes) precede every record body.
inline constexpr std::size_t kRecordPrefixSize = 9;

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

using StringMap = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;  // 0 is reserved ("no schema")
  std::string name;      // e.g. "usvt::msg::RadarScan"
  std::string encoding;  // e.g. "omgidl"
  std::string data;      // e.g. the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  StringMap metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // [ns] when the recorder received it
  std::uint64_t publish_time = 0;  // [ns] when the publisher wrote it
  std::vector<std::uint8_t> data;
};

struct Metadata {
  std::string name;
  StringMap entries;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;  // file offset of the Chunk record's opcode
  std::uint64_t chunk_length = 0;        // whole Chunk record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

enum class Compression { kNone, kZstd, kLz4 };

// "" (none), "zstd", "lz4": the names the Chunk record carries.
const char* to_string(Compression compression);
// Accepts "none" or "" for kNone.
Expected<Compression> parse_compression(const std::string& name);
// Whether this build can write and read the compression (zstd/lz4 are optional at build time).
bool compression_available(Compression compression);

// CRC-32 (ISO-HDLC, the zlib polynomial) as MCAP uses it; pass the previous value to continue a running CRC.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t previous = 0);

// Compresses `input` into `output` (replacing its content).
Status compress(Compression compression, const std::uint8_t* input, std::size_t size,
                std::vector<std::uint8_t>& output);
// Decompresses into exactly `uncompressed_size` bytes; fails on any mismatch.
Status decompress(Compression compression, const std::uint8_t* input, std::size_t size,
                  std::uint64_t uncompressed_size, std::vector<std::uint8_t>& output);

}  // namespace usvt::mcap
