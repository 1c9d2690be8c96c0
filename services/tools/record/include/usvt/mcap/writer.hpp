#pragma once
// MCAP writer: chunked, indexed, crash-safe (a chunk is closed and fsync'd at least every
// `chunk_max_duration_s`), optionally split into numbered files by size or duration.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "usvt/mcap/format.hpp"

namespace usvt::mcap {

struct WriterOptions {
  Compression compression = Compression::kNone;
  std::uint64_t chunk_size_bytes = 4u << 20;  // close a chunk once its records reach this [bytes]
  double chunk_max_duration_s = 1.0;          // close (and fsync) an open chunk at least this often [s, wall]
  bool fsync_chunks = true;                   // fsync after every closed chunk (power-cut safety)
  std::uint64_t split_size_bytes = 0;         // start a new file past this size [bytes]; 0: never
  double split_duration_s = 0.0;              // start a new file past this span of log time [s]; 0: never
  std::string profile;                        // Header profile ("" for none)
  std::string library = "usvt-mcap";          // Header library
};

struct WriterCounters {
  std::uint64_t messages = 0;
  std::uint64_t message_bytes = 0;  // payload bytes
  std::uint64_t chunks = 0;
  std::uint64_t files = 0;
};

class Writer {
 public:
  // Creates (truncates) the file. With splitting on, files are "<stem>_0000<ext>", "<stem>_0001<ext>", ...
  // Fails with kIoError when the file cannot be created, kUnsupported for a compression not built in.
  static Expected<Writer> open(const std::string& path, const WriterOptions& options);
  ~Writer();  // close()s; an error there is logged
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Registers a schema; schema.id 0 assigns the next free id. Returns the id. kInvalidArgument for a reused
  // id.
  Expected<std::uint16_t> add_schema(Schema schema);
  // Registers a channel; with keep_id false the next free id is assigned. Returns the id.
  Expected<std::uint16_t> add_channel(Channel channel, bool keep_id = false);
  // A Metadata record (repeated in every split file).
  Status add_metadata(const Metadata& metadata);
  // Appends a message to the open chunk; kInvalidArgument for an unknown channel, kIoError on a write
  // failure.
  Status write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
               const std::uint8_t* data, std::size_t size, std::uint32_t sequence = 0);
  // Closes the open chunk if it is older than chunk_max_duration_s at `now`. Call this periodically when
  // messages may stop arriving.
  Status poll(std::chrono::steady_clock::time_point now);
  // Closes the open chunk now (and fsyncs it).
  Status flush();
  // Writes DataEnd, the summary and the footer; idempotent.
  Status close();

  [[nodiscard]] const std::vector<std::string>& files() const;
  [[nodiscard]] const WriterCounters& counters() const;

 private:
  struct Impl;
  explicit Writer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace usvt::mcap
