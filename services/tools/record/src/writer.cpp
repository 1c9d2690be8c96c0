#include "usvt/mcap/writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <set>

#include "bytes.hpp"
#include "usvt/common/log.hpp"

namespace usvt::mcap {

namespace {

struct MetadataIndexEntry {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};

std::string numbered_path(const std::string& path, std::uint64_t index) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  const std::string stem = has_ext ? path.substr(0, dot) : path;
  const std::string ext = has_ext ? path.substr(dot) : std::string(".mcap");
  char number[16];
  std::snprintf(number, sizeof(number), "_%04llu", static_cast<unsigned long long>(index));
  return stem + number + ext;
}

}  // namespace

struct Writer::Impl {
  std::string path;
  WriterOptions options;
  int fd = -1;
  bool closed = false;
  std::vector<std::string> files;
  WriterCounters counters;

  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Metadata> metadata;
  std::uint16_t next_schema_id = 1;
  std::uint16_t next_channel_id = 0;

  // Per file.
  std::uint64_t file_offset = 0;
  std::set<std::uint16_t> file_schemas;
  std::set<std::uint16_t> file_channels;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndexEntry> metadata_indexes;
  Statistics stats;
  bool file_has_messages = false;

  // Open chunk.
  std::vector<std::uint8_t> chunk_records;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_message_index;
  std::uint64_t chunk_start_time = 0;
  std::uint64_t chunk_end_time = 0;
  std::chrono::steady_clock::time_point chunk_opened;
  std::vector<std::uint8_t> compressed;

  [[nodiscard]] std::string current_path() const { return files.empty() ? path : files.back(); }

  Status write_all(const std::vector<std::uint8_t>& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        return error(StatusCode::kIoError, current_path() + ": write at byte " +
                                               std::to_string(file_offset + done) + ": " +
                                               std::strerror(errno));
      }
      done += static_cast<std::size_t>(n);
    }
    file_offset += bytes.size();
    return Status::ok();
  }

  Status sync() {
    if (options.fsync_chunks && ::fsync(fd) != 0) {
      return error(StatusCode::kIoError, current_path() + ": fsync: " + std::strerror(errno));
    }
    return Status::ok();
  }

  Status open_file() {
    const std::string file = (options.split_size_bytes > 0 || options.split_duration_s > 0.0)
                                 ? numbered_path(path, counters.files)
                                 : path;
    fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return error(StatusCode::kIoError, file + ": cannot create: " + std::strerror(errno));
    files.push_back(file);
    ++counters.files;
    file_offset = 0;
    file_schemas.clear();
    file_channels.clear();
    chunk_indexes.clear();
    metadata_indexes.clear();
    stats = Statistics{};
    file_has_messages = false;

    std::vector<std::uint8_t> out(kMagic, kMagic + kMagicSize);
    detail::ByteSink sink(out);
    const std::size_t at = sink.begin_record(Opcode::kHeader);
    sink.str(options.profile);
    sink.str(options.library);
    sink.end_record(at);
    USVT_RETURN_IF_ERROR(write_all(out));
    for (const auto& [id, channel] : channels)
      USVT_RETURN_IF_ERROR(write_channel_records(id));
    for (const auto& m : metadata)
      USVT_RETURN_IF_ERROR(write_metadata_record(m));
    return sync();
  }

  // Schema (if not yet in this file) and channel as top-level records between chunks.
  Status write_channel_records(std::uint16_t channel_id) {
    const Channel& channel = channels.at(channel_id);
    std::vector<std::uint8_t> out;
    detail::ByteSink sink(out);
    if (channel.schema_id != 0 && file_schemas.count(channel.schema_id) == 0) {
      const std::size_t at = sink.begin_record(Opcode::kSchema);
      detail::encode_schema(sink, schemas.at(channel.schema_id));
      sink.end_record(at);
      file_schemas.insert(channel.schema_id);
    }
    const std::size_t at = sink.begin_record(Opcode::kChannel);
    detail::encode_channel(sink, channel);
    sink.end_record(at);
    file_channels.insert(channel_id);
    return write_all(out);
  }

  Status write_metadata_record(const Metadata& m) {
    std::vector<std::uint8_t> out;
    detail::ByteSink sink(out);
    const std::size_t at = sink.begin_record(Opcode::kMetadata);
    detail::encode_metadata(sink, m);
    sink.end_record(at);
    metadata_indexes.push_back({file_offset, out.size(), m.name});
    ++stats.metadata_count;
    return write_all(out);
  }

  Status close_chunk() {
    if (chunk_records.empty()) return Status::ok();
    const Compression compression = options.compression;
    USVT_RETURN_IF_ERROR(compress(compression, chunk_records.data(), chunk_records.size(), compressed));
    const std::uint32_t crc = crc32(chunk_records.data(), chunk_records.size());

    std::vector<std::uint8_t> out;
    out.reserve(compressed.size() + 256);
    detail::ByteSink sink(out);
    ChunkIndex index;
    index.message_start_time = chunk_start_time;
    index.message_end_time = chunk_end_time;
    index.chunk_start_offset = file_offset;
    index.compression = to_string(compression);
    index.compressed_size = compressed.size();
    index.uncompressed_size = chunk_records.size();
    const std::size_t at = sink.begin_record(Opcode::kChunk);
    sink.u64(chunk_start_time);
    sink.u64(chunk_end_time);
    sink.u64(chunk_records.size());
    sink.u32(crc);
    sink.str(index.compression);
    sink.u64(compressed.size());
    sink.raw(compressed.data(), compressed.size());
    sink.end_record(at);
    index.chunk_length = out.size();
    for (const auto& [channel, entries] : chunk_message_index) {
      index.message_index_offsets[channel] = file_offset + out.size();
      const std::size_t mat = sink.begin_record(Opcode::kMessageIndex);
      sink.u16(channel);
      sink.u32(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [time, offset] : entries) {
        sink.u64(time);
        sink.u64(offset);
      }
      sink.end_record(mat);
    }
    index.message_index_length = out.size() - index.chunk_length;
    USVT_RETURN_IF_ERROR(write_all(out));
    USVT_RETURN_IF_ERROR(sync());
    chunk_indexes.push_back(std::move(index));
    ++stats.chunk_count;
    ++counters.chunks;
    chunk_records.clear();
    chunk_message_index.clear();
    return Status::ok();
  }

  Status close_file() {
    if (fd < 0) return Status::ok();
    USVT_RETURN_IF_ERROR(close_chunk());
    std::vector<std::uint8_t> out;
    detail::ByteSink sink(out);
    const std::size_t at = sink.begin_record(Opcode::kDataEnd);
    sink.u32(0);  // data section CRC not computed
    sink.end_record(at);
    USVT_RETURN_IF_ERROR(write_all(out));

    const std::uint64_t summary_start = file_offset;
    std::vector<std::uint8_t> summary;
    detail::ByteSink s(summary);
    struct Group {
      Opcode opcode;
      std::uint64_t start;
      std::uint64_t length;
    };
    std::vector<Group> groups;
    auto group = [&](Opcode op, const auto& emit) {
      const std::size_t begin = s.size();
      emit();
      if (s.size() > begin) groups.push_back({op, summary_start + begin, s.size() - begin});
    };
    group(Opcode::kSchema, [&] {
      for (const std::uint16_t id : file_schemas) {
        const std::size_t a = s.begin_record(Opcode::kSchema);
        detail::encode_schema(s, schemas.at(id));
        s.end_record(a);
      }
    });
    group(Opcode::kChannel, [&] {
      for (const std::uint16_t id : file_channels) {
        const std::size_t a = s.begin_record(Opcode::kChannel);
        detail::encode_channel(s, channels.at(id));
        s.end_record(a);
      }
    });
    group(Opcode::kStatistics, [&] {
      stats.schema_count = static_cast<std::uint16_t>(file_schemas.size());
      stats.channel_count = static_cast<std::uint32_t>(file_channels.size());
      const std::size_t a = s.begin_record(Opcode::kStatistics);
      s.u64(stats.message_count);
      s.u16(stats.schema_count);
      s.u32(stats.channel_count);
      s.u32(stats.attachment_count);
      s.u32(stats.metadata_count);
      s.u32(stats.chunk_count);
      s.u64(stats.message_start_time);
      s.u64(stats.message_end_time);
      s.u32(static_cast<std::uint32_t>(stats.channel_message_counts.size() * 10));
      for (const auto& [channel, count] : stats.channel_message_counts) {
        s.u16(channel);
        s.u64(count);
      }
      s.end_record(a);
    });
    group(Opcode::kMetadataIndex, [&] {
      for (const auto& m : metadata_indexes) {
        const std::size_t a = s.begin_record(Opcode::kMetadataIndex);
        s.u64(m.offset);
        s.u64(m.length);
        s.str(m.name);
        s.end_record(a);
      }
    });
    group(Opcode::kChunkIndex, [&] {
      for (const auto& c : chunk_indexes) {
        const std::size_t a = s.begin_record(Opcode::kChunkIndex);
        s.u64(c.message_start_time);
        s.u64(c.message_end_time);
        s.u64(c.chunk_start_offset);
        s.u64(c.chunk_length);
        s.u32(static_cast<std::uint32_t>(c.message_index_offsets.size() * 10));
        for (const auto& [channel, offset] : c.message_index_offsets) {
          s.u16(channel);
          s.u64(offset);
        }
        s.u64(c.message_index_length);
        s.str(c.compression);
        s.u64(c.compressed_size);
        s.u64(c.uncompressed_size);
        s.end_record(a);
      }
    });
    const std::uint64_t summary_offset_start = summary_start + s.size();
    for (const auto& g : groups) {
      const std::size_t a = s.begin_record(Opcode::kSummaryOffset);
      s.u8(static_cast<std::uint8_t>(g.opcode));
      s.u64(g.start);
      s.u64(g.length);
      s.end_record(a);
    }
    s.u8(static_cast<std::uint8_t>(Opcode::kFooter));
    s.u64(20);  // footer body: two offsets and the CRC
    s.u64(summary_start);
    s.u64(summary_offset_start);
    // The CRC covers the summary, the summary offsets and the footer up to this field.
    s.u32(crc32(summary.data(), summary.size()));
    s.raw(kMagic, kMagicSize);
    USVT_RETURN_IF_ERROR(write_all(summary));
    USVT_RETURN_IF_ERROR(sync());
    const int rc = ::close(fd);
    fd = -1;
    if (rc != 0) return error(StatusCode::kIoError, current_path() + ": close: " + std::strerror(errno));
    return Status::ok();
  }

  bool split_due(std::uint64_t log_time) const {
    if (!file_has_messages) return false;
    if (options.split_size_bytes > 0 && file_offset + chunk_records.size() >= options.split_size_bytes)
      return true;
    if (options.split_duration_s > 0.0) {
      const double span_s = static_cast<double>(log_time - stats.message_start_time) * 1e-9;
      if (log_time > stats.message_start_time && span_s >= options.split_duration_s) return true;
    }
    return false;
  }
};

Writer::Writer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Writer::Writer(Writer&&) noexcept = default;
Writer& Writer::operator=(Writer&& other) noexcept {
  if (this != &other) {
    if (impl_) (void)close();
    impl_ = std::move(other.impl_);
  }
  return *this;
}
Writer::~Writer() {
  if (!impl_) return;
  const Status st = close();
  if (!st.is_ok()) log::get().error("mcap writer: {}", st.to_string());
}

Expected<Writer> Writer::open(const std::string& path, const WriterOptions& options) {
  if (!compression_available(options.compression)) {
    return error(StatusCode::kUnsupported, std::string("compression '") + to_string(options.compression) +
                                               "' not built into this usvt");
  }
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->options = options;
  USVT_RETURN_IF_ERROR(impl->open_file());
  impl->chunk_opened = std::chrono::steady_clock::now();
  return Writer(std::move(impl));
}

Expected<std::uint16_t> Writer::add_schema(Schema schema) {
  if (schema.id == 0) {
    while (impl_->schemas.count(impl_->next_schema_id) != 0)
      ++impl_->next_schema_id;
    schema.id = impl_->next_schema_id++;
  } else if (impl_->schemas.count(schema.id) != 0) {
    return error(StatusCode::kInvalidArgument, "schema id " + std::to_string(schema.id) + " already used");
  }
  const std::uint16_t id = schema.id;
  impl_->schemas[id] = std::move(schema);
  return id;
}

Expected<std::uint16_t> Writer::add_channel(Channel channel, bool keep_id) {
  if (channel.schema_id != 0 && impl_->schemas.count(channel.schema_id) == 0) {
    return error(StatusCode::kInvalidArgument,
                 "channel '" + channel.topic + "': unknown schema id " + std::to_string(channel.schema_id));
  }
  if (!keep_id) {
    while (impl_->channels.count(impl_->next_channel_id) != 0)
      ++impl_->next_channel_id;
    channel.id = impl_->next_channel_id++;
  } else if (impl_->channels.count(channel.id) != 0) {
    return error(StatusCode::kInvalidArgument, "channel id " + std::to_string(channel.id) + " already used");
  }
  const std::uint16_t id = channel.id;
  impl_->channels[id] = std::move(channel);
  // Written at top level, so a damaged chunk never takes a channel definition with it.
  USVT_RETURN_IF_ERROR(impl_->close_chunk());
  USVT_RETURN_IF_ERROR(impl_->write_channel_records(id));
  return id;
}

Status Writer::add_metadata(const Metadata& metadata) {
  impl_->metadata.push_back(metadata);
  USVT_RETURN_IF_ERROR(impl_->close_chunk());
  return impl_->write_metadata_record(metadata);
}

Status Writer::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                     const std::uint8_t* data, std::size_t size, std::uint32_t sequence) {
  Impl& w = *impl_;
  if (w.closed) return error(StatusCode::kInvalidArgument, w.current_path() + ": write after close");
  if (w.channels.count(channel_id) == 0) {
    return error(StatusCode::kInvalidArgument, "write on unknown channel id " + std::to_string(channel_id));
  }
  if (w.split_due(log_time)) {
    USVT_RETURN_IF_ERROR(w.close_file());
    USVT_RETURN_IF_ERROR(w.open_file());
  }
  const auto now = std::chrono::steady_clock::now();
  if (w.chunk_records.empty()) {
    w.chunk_start_time = log_time;
    w.chunk_end_time = log_time;
    w.chunk_opened = now;
  }
  w.chunk_message_index[channel_id].emplace_back(log_time, w.chunk_records.size());
  detail::ByteSink sink(w.chunk_records);
  const std::size_t at = sink.begin_record(Opcode::kMessage);
  detail::encode_message(sink, channel_id, sequence, log_time, publish_time, data, size);
  sink.end_record(at);
  w.chunk_start_time = std::min(w.chunk_start_time, log_time);
  w.chunk_end_time = std::max(w.chunk_end_time, log_time);

  if (!w.file_has_messages) {
    w.stats.message_start_time = log_time;
    w.stats.message_end_time = log_time;
    w.file_has_messages = true;
  }
  w.stats.message_start_time = std::min(w.stats.message_start_time, log_time);
  w.stats.message_end_time = std::max(w.stats.message_end_time, log_time);
  ++w.stats.message_count;
  ++w.stats.channel_message_counts[channel_id];
  ++w.counters.messages;
  w.counters.message_bytes += size;

  if (w.chunk_records.size() >= w.options.chunk_size_bytes) return w.close_chunk();
  return poll(now);
}

Status Writer::poll(std::chrono::steady_clock::time_point now) {
  Impl& w = *impl_;
  if (w.chunk_records.empty()) return Status::ok();
  const double age_s = std::chrono::duration<double>(now - w.chunk_opened).count();
  if (age_s >= w.options.chunk_max_duration_s) return w.close_chunk();
  return Status::ok();
}

Status Writer::flush() {
  return impl_->close_chunk();
}

Status Writer::close() {
  if (!impl_ || impl_->closed) return Status::ok();
  impl_->closed = true;
  return impl_->close_file();
}

const std::vector<std::string>& Writer::files() const {
  return impl_->files;
}
const WriterCounters& Writer::counters() const {
  return impl_->counters;
}

}  // namespace usvt::mcap
