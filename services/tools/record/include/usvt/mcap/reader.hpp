#pragma once
// MCAP reader: sequential (every record from the start, resynchronising past damage) and indexed (through
// the summary, in log-time order). Damage never throws or crashes: it becomes a ReadIssue naming the file and
// byte offset, and everything outside the damaged record stays readable.

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "usvt/mcap/format.hpp"
#include "usvt/mcap/writer.hpp"

namespace usvt::mcap {

struct ReadIssue {
  std::string file;
  std::uint64_t offset = 0;  // byte offset of the damaged record or field
  std::string what;
  [[nodiscard]] std::string to_string() const;  // "file:offset: what"
};

struct ReadReport {
  std::vector<ReadIssue> issues;
  std::uint64_t chunks_read = 0;
  std::uint64_t chunks_skipped = 0;  // CRC mismatch, bad compression, unparsable
  std::uint64_t bytes_skipped = 0;   // bytes passed over while resynchronising
  std::uint64_t messages = 0;        // messages delivered
  bool truncated = false;            // the file ends inside a record
  bool used_index = false;
  std::uint64_t valid_end = 0;  // offset just past the last intact record of the data section
};

struct ReadOptions {
  std::uint64_t start_time = 0;                                        // [ns] log time, inclusive
  std::uint64_t end_time = std::numeric_limits<std::uint64_t>::max();  // [ns] log time, inclusive
  std::function<bool(const Channel&)> channel_filter;                  // empty: all channels
};

// Return false to stop reading.
using MessageCallback = std::function<bool(const Channel& channel, const Message& message)>;

class Reader {
 public:
  // kNotFound when the file cannot be opened; kParseError ("file:0: ...") when it does not start with the
  // MCAP magic. A missing or damaged summary is not an error: has_summary() is false and reads go sequential.
  static Expected<Reader> open(const std::string& path);
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[nodiscard]] const std::string& path() const;
  [[nodiscard]] std::uint64_t file_size() const;
  [[nodiscard]] bool has_summary() const;
  // Issues found while opening (e.g. a summary CRC mismatch).
  [[nodiscard]] const std::vector<ReadIssue>& open_issues() const;
  // Known so far: from the summary after open(), completed by any sequential read.
  [[nodiscard]] const std::map<std::uint16_t, Schema>& schemas() const;
  [[nodiscard]] const std::map<std::uint16_t, Channel>& channels() const;
  [[nodiscard]] const std::vector<Metadata>& metadata() const;
  [[nodiscard]] const std::optional<Statistics>& statistics() const;
  [[nodiscard]] const std::vector<ChunkIndex>& chunk_indexes() const;

  // Every message in file order, filtered by `options`; damage is reported in `report` and skipped.
  // Returns an error only for I/O failures.
  Status read_sequential(const ReadOptions& options, const MessageCallback& callback, ReadReport& report);
  // Messages in log-time order via the chunk indexes; kNotFound when there is no summary.
  Status read_indexed(const ReadOptions& options, const MessageCallback& callback, ReadReport& report);
  // Indexed when a summary exists, sequential otherwise (then in file order).
  Status read_messages(const ReadOptions& options, const MessageCallback& callback, ReadReport& report);

 private:
  struct Impl;
  explicit Reader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct TopicInfo {
  std::uint16_t channel_id = 0;
  std::string topic;
  std::string schema_name;
  std::string message_encoding;
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t first_log_time = 0;  // [ns]
  std::uint64_t last_log_time = 0;   // [ns]
};

struct FileInfo {
  std::string path;
  std::uint64_t file_size = 0;
  bool indexed = false;
  std::uint64_t messages = 0;
  std::uint64_t start_time = 0;  // [ns] first log time
  std::uint64_t end_time = 0;    // [ns] last log time
  std::uint64_t chunks = 0;
  std::vector<TopicInfo> topics;
  std::vector<Metadata> metadata;
  ReadReport report;
};

// Reads the whole file and sums per topic (what `usvt-record info` prints).
Expected<FileInfo> inspect(const std::string& path);

struct RecoverReport {
  std::uint64_t messages = 0;  // messages written to the output
  std::uint64_t channels = 0;
  ReadReport read;  // what the sequential read of the input found
};

// Reads `input` sequentially past any damage and writes every intact message with a fresh index and summary
// to `output` (must differ from input). Messages on channels whose definition was lost are counted as issues.
Expected<RecoverReport> recover(const std::string& input, const std::string& output,
                                const WriterOptions& options = {});

}  // namespace usvt::mcap
