#include "usvt/mcap/reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>
#include <tuple>

#include "bytes.hpp"

namespace usvt::mcap {

std::string ReadIssue::to_string() const {
  return file + ":" + std::to_string(offset) + ": " + what;
}

namespace {

constexpr std::uint64_t kFooterRecordSize = kRecordPrefixSize + 20;
// Fixed part of a Chunk body: start, end, uncompressed size, crc, compression length, records length.
constexpr std::uint64_t kChunkFixedSize = 8 + 8 + 8 + 4 + 4 + 8;
// Schema/channel/metadata records larger than this are not believed while resynchronising.
constexpr std::uint64_t kMaxSmallRecord = 16u << 20;

bool known_opcode(std::uint8_t op) {
  return op >= 0x01 && op <= 0x0F;
}

std::string opcode_name(std::uint8_t op) {
  static const char* const names[] = {"?",          "Header",        "Footer",          "Schema",
                                      "Channel",    "Message",       "Chunk",           "MessageIndex",
                                      "ChunkIndex", "Attachment",    "AttachmentIndex", "Statistics",
                                      "Metadata",   "MetadataIndex", "SummaryOffset",   "DataEnd"};
  if (op < sizeof(names) / sizeof(names[0])) return names[op];
  return "opcode 0x" + std::to_string(op);
}

struct ChunkHeader {
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::uint64_t records_size = 0;
  std::size_t records_offset = 0;  // within the chunk body
};

bool parse_chunk_header(detail::ByteSource& in, ChunkHeader& h) {
  if (!(in.u64(h.start_time) && in.u64(h.end_time) && in.u64(h.uncompressed_size) && in.u32(h.crc)))
    return false;
  std::uint32_t n = 0;
  if (!in.u32(n) || n > 16 || in.remaining() < n) return false;
  h.compression.assign(reinterpret_cast<const char*>(in.here()), n);
  in.skip(n);
  if (!in.u64(h.records_size)) return false;
  h.records_offset = in.pos();
  return in.remaining() >= h.records_size;
}

}  // namespace

struct Reader::Impl {
  std::string path;
  int fd = -1;
  std::uint64_t size = 0;
  bool summary = false;
  std::vector<ReadIssue> open_issues;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Metadata> metadata;
  std::optional<Statistics> statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<std::uint8_t> chunk_buffer;

  ~Impl() {
    if (fd >= 0) ::close(fd);
  }

  ReadIssue issue(std::uint64_t offset, std::string what) const { return {path, offset, std::move(what)}; }

  Status pread_exact(std::uint64_t offset, std::size_t n, std::vector<std::uint8_t>& out) const {
    out.resize(n);
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd, out.data() + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0) {
        if (errno == EINTR) continue;
        return error(StatusCode::kIoError,
                     path + ":" + std::to_string(offset + done) + ": read: " + std::strerror(errno));
      }
      if (r == 0)
        return error(StatusCode::kIoError,
                     path + ":" + std::to_string(offset + done) + ": unexpected end of file");
      done += static_cast<std::size_t>(r);
    }
    return Status::ok();
  }

  void load_summary() {
    if (size < 2 * kMagicSize + kFooterRecordSize) return;
    std::vector<std::uint8_t> tail;
    const std::uint64_t footer_at = size - kMagicSize - kFooterRecordSize;
    if (!pread_exact(footer_at, kFooterRecordSize + kMagicSize, tail).is_ok()) return;
    if (std::memcmp(tail.data() + kFooterRecordSize, kMagic, kMagicSize) != 0) return;  // no closing magic
    detail::ByteSource in(tail.data(), tail.size());
    std::uint8_t op = 0;
    std::uint64_t len = 0, summary_start = 0, summary_offset_start = 0;
    std::uint32_t crc = 0;
    if (!(in.u8(op) && in.u64(len) && in.u64(summary_start) && in.u64(summary_offset_start) && in.u32(crc)) ||
        op != static_cast<std::uint8_t>(Opcode::kFooter) || len != 20) {
      open_issues.push_back(issue(footer_at, "footer record malformed; reading sequentially"));
      return;
    }
    if (summary_start == 0) return;
    if (summary_start < kMagicSize || summary_start > footer_at) {
      open_issues.push_back(issue(footer_at, "footer points outside the file; reading sequentially"));
      return;
    }
    std::vector<std::uint8_t> bytes;
    if (!pread_exact(summary_start,
                     static_cast<std::size_t>(footer_at + kRecordPrefixSize + 16 - summary_start), bytes)
             .is_ok()) {
      return;
    }
    if (crc != 0 && crc32(bytes.data(), bytes.size()) != crc) {
      open_issues.push_back(issue(summary_start, "summary CRC mismatch; reading sequentially"));
      return;
    }
    const std::size_t summary_size = static_cast<std::size_t>(footer_at - summary_start);
    detail::ByteSource s(bytes.data(), summary_size);
    std::map<std::uint16_t, Schema> new_schemas;
    std::map<std::uint16_t, Channel> new_channels;
    std::vector<ChunkIndex> new_chunks;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_at;
    std::optional<Statistics> new_stats;
    while (s.remaining() > 0) {
      const std::uint64_t at = summary_start + s.pos();
      std::uint8_t rop = 0;
      std::uint64_t rlen = 0;
      if (!s.u8(rop) || !s.u64(rlen) || s.remaining() < rlen) {
        open_issues.push_back(issue(at, "summary record truncated; reading sequentially"));
        return;
      }
      detail::ByteSource body(s.here(), static_cast<std::size_t>(rlen));
      s.skip(static_cast<std::size_t>(rlen));
      bool ok = true;
      switch (static_cast<Opcode>(rop)) {
        case Opcode::kSchema: {
          Schema x;
          ok = detail::decode_schema(body, x);
          new_schemas[x.id] = x;
          break;
        }
        case Opcode::kChannel: {
          Channel x;
          ok = detail::decode_channel(body, x);
          new_channels[x.id] = x;
          break;
        }
        case Opcode::kChunkIndex: {
          ChunkIndex x;
          ok = detail::decode_chunk_index(body, x) && x.chunk_start_offset + x.chunk_length <= summary_start;
          new_chunks.push_back(x);
          break;
        }
        case Opcode::kStatistics: {
          Statistics x;
          ok = detail::decode_statistics(body, x);
          new_stats = x;
          break;
        }
        case Opcode::kMetadataIndex: {
          std::uint64_t moff = 0, mlen = 0;
          ok = body.u64(moff) && body.u64(mlen) && moff + mlen <= summary_start;
          metadata_at.emplace_back(moff, mlen);
          break;
        }
        default:
          break;
      }
      if (!ok) {
        open_issues.push_back(
            issue(at, opcode_name(rop) + " record in the summary malformed; reading sequentially"));
        return;
      }
    }
    for (const auto& [moff, mlen] : metadata_at) {
      std::vector<std::uint8_t> rec;
      Metadata m;
      if (mlen < kRecordPrefixSize || !pread_exact(moff, static_cast<std::size_t>(mlen), rec).is_ok())
        continue;
      detail::ByteSource body(rec.data() + kRecordPrefixSize, rec.size() - kRecordPrefixSize);
      if (rec[0] == static_cast<std::uint8_t>(Opcode::kMetadata) && detail::decode_metadata(body, m)) {
        metadata.push_back(m);
      } else {
        open_issues.push_back(issue(moff, "metadata record named by the index is malformed"));
      }
    }
    schemas = std::move(new_schemas);
    channels = std::move(new_channels);
    chunk_indexes = std::move(new_chunks);
    statistics = new_stats;
    summary = true;
  }

  // Parses the records inside a decompressed chunk; returns false to stop (callback said so).
  bool parse_chunk_records(const std::vector<std::uint8_t>& records, std::uint64_t chunk_offset,
                           const ReadOptions& options, const MessageCallback& callback, ReadReport& report,
                           std::vector<Message>* collect) {
    detail::ByteSource in(records.data(), records.size());
    while (in.remaining() > 0) {
      const std::size_t at = in.pos();
      std::uint8_t op = 0;
      std::uint64_t len = 0;
      if (!in.u8(op) || !in.u64(len) || in.remaining() < len) {
        report.issues.push_back(issue(chunk_offset, "chunk's record at inner offset " + std::to_string(at) +
                                                        " overruns the chunk; rest of chunk skipped"));
        return true;
      }
      detail::ByteSource body(in.here(), static_cast<std::size_t>(len));
      in.skip(static_cast<std::size_t>(len));
      bool ok = true;
      if (op == static_cast<std::uint8_t>(Opcode::kSchema)) {
        Schema x;
        ok = detail::decode_schema(body, x);
        if (ok) schemas[x.id] = x;
      } else if (op == static_cast<std::uint8_t>(Opcode::kChannel)) {
        Channel x;
        ok = detail::decode_channel(body, x);
        if (ok) channels[x.id] = x;
      } else if (op == static_cast<std::uint8_t>(Opcode::kMessage)) {
        Message m;
        ok = detail::decode_message(body, m);
        if (ok && !deliver(std::move(m), chunk_offset, options, callback, report, collect)) return false;
      }
      if (!ok) {
        report.issues.push_back(issue(chunk_offset, opcode_name(op) + " record at inner offset " +
                                                        std::to_string(at) + " malformed; skipped"));
      }
    }
    return true;
  }

  bool deliver(Message m, std::uint64_t offset, const ReadOptions& options, const MessageCallback& callback,
               ReadReport& report, std::vector<Message>* collect) {
    const auto ch = channels.find(m.channel_id);
    if (ch == channels.end()) {
      report.issues.push_back(
          issue(offset, "message on unknown channel " + std::to_string(m.channel_id) + " dropped"));
      return true;
    }
    if (m.log_time < options.start_time || m.log_time > options.end_time) return true;
    if (options.channel_filter && !options.channel_filter(ch->second)) return true;
    if (collect != nullptr) {
      collect->push_back(std::move(m));
      return true;
    }
    ++report.messages;
    return callback(ch->second, m);
  }

  // Decompresses and CRC-checks a chunk body; an issue (and false) on damage.
  bool decode_chunk(const std::uint8_t* body, std::size_t body_size, std::uint64_t offset,
                    std::vector<std::uint8_t>& records, ReadReport& report,
                    ChunkHeader* out_header = nullptr) {
    detail::ByteSource in(body, body_size);
    ChunkHeader h;
    if (!parse_chunk_header(in, h)) {
      report.issues.push_back(issue(offset, "chunk header malformed; chunk skipped"));
      return false;
    }
    const auto compression = parse_compression(h.compression);
    if (!compression) {
      report.issues.push_back(issue(offset, "chunk: " + compression.status().message() + "; chunk skipped"));
      return false;
    }
    if (h.uncompressed_size > (1ULL << 32)) {
      report.issues.push_back(issue(offset, "chunk declares an implausible size; chunk skipped"));
      return false;
    }
    const Status st = decompress(*compression, body + h.records_offset,
                                 static_cast<std::size_t>(h.records_size), h.uncompressed_size, records);
    if (!st.is_ok()) {
      report.issues.push_back(issue(offset, "chunk: " + st.message() + "; chunk skipped"));
      return false;
    }
    if (h.crc != 0 && crc32(records.data(), records.size()) != h.crc) {
      report.issues.push_back(issue(offset, "chunk CRC mismatch; chunk skipped"));
      return false;
    }
    if (out_header != nullptr) *out_header = h;
    return true;
  }

  // Whether a plausible record starts at `offset` (used to resynchronise after damage).
  bool plausible_record(std::uint64_t offset) {
    if (size - offset < kRecordPrefixSize) return false;
    std::vector<std::uint8_t> head;
    const std::size_t want =
        static_cast<std::size_t>(std::min<std::uint64_t>(size - offset, kRecordPrefixSize + 64));
    if (!pread_exact(offset, want, head).is_ok()) return false;
    detail::ByteSource in(head.data(), head.size());
    std::uint8_t op = 0;
    std::uint64_t len = 0;
    in.u8(op);
    in.u64(len);
    if (len > size - offset - kRecordPrefixSize) return false;
    if (op == static_cast<std::uint8_t>(Opcode::kChunk)) {
      if (len < kChunkFixedSize) return false;
      detail::ByteSource body(in.here(), in.remaining());
      std::uint64_t start = 0, end = 0, usize = 0, rsize = 0;
      std::uint32_t crc = 0, clen = 0;
      if (!(body.u64(start) && body.u64(end) && body.u64(usize) && body.u32(crc) && body.u32(clen)))
        return false;
      if (start > end || clen > 8 || body.remaining() < clen + 8) return false;
      if (!parse_compression(std::string(reinterpret_cast<const char*>(body.here()), clen))) return false;
      body.skip(clen);
      if (!body.u64(rsize)) return false;
      return rsize == len - kChunkFixedSize - clen;
    }
    if (op == static_cast<std::uint8_t>(Opcode::kSchema) ||
        op == static_cast<std::uint8_t>(Opcode::kChannel) ||
        op == static_cast<std::uint8_t>(Opcode::kMetadata)) {
      if (len > kMaxSmallRecord) return false;
      std::vector<std::uint8_t> rec;
      if (!pread_exact(offset + kRecordPrefixSize, static_cast<std::size_t>(len), rec).is_ok()) return false;
      detail::ByteSource body(rec.data(), rec.size());
      Schema s;
      Channel c;
      Metadata m;
      const bool ok = op == 0x03
                          ? detail::decode_schema(body, s)
                          : (op == 0x04 ? detail::decode_channel(body, c) : detail::decode_metadata(body, m));
      return ok && body.remaining() == 0;
    }
    if (op == static_cast<std::uint8_t>(Opcode::kDataEnd)) return len == 4;
    return false;
  }

  // The next plausible record boundary after `from`, or size if none.
  std::uint64_t resync(std::uint64_t from) {
    constexpr std::size_t kWindow = 1u << 20;
    std::vector<std::uint8_t> window;
    for (std::uint64_t base = from; base < size; base += kWindow) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(kWindow, size - base));
      if (!pread_exact(base, n, window).is_ok()) return size;
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t op = window[i];
        if ((op == 0x03 || op == 0x04 || op == 0x06 || op == 0x0C || op == 0x0F) &&
            plausible_record(base + i)) {
          return base + i;
        }
      }
    }
    return size;
  }
};

Reader::Reader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;

Expected<Reader> Reader::open(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (impl->fd < 0) return error(StatusCode::kNotFound, path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(impl->fd, &st) != 0)
    return error(StatusCode::kIoError, path + ": stat: " + std::strerror(errno));
  impl->size = static_cast<std::uint64_t>(st.st_size);
  std::vector<std::uint8_t> magic;
  if (impl->size < kMagicSize || !impl->pread_exact(0, kMagicSize, magic).is_ok() ||
      std::memcmp(magic.data(), kMagic, kMagicSize) != 0) {
    return error(StatusCode::kParseError, path + ":0: not an MCAP file (no magic)");
  }
  impl->load_summary();
  return Reader(std::move(impl));
}

const std::string& Reader::path() const {
  return impl_->path;
}
std::uint64_t Reader::file_size() const {
  return impl_->size;
}
bool Reader::has_summary() const {
  return impl_->summary;
}
const std::vector<ReadIssue>& Reader::open_issues() const {
  return impl_->open_issues;
}
const std::map<std::uint16_t, Schema>& Reader::schemas() const {
  return impl_->schemas;
}
const std::map<std::uint16_t, Channel>& Reader::channels() const {
  return impl_->channels;
}
const std::vector<Metadata>& Reader::metadata() const {
  return impl_->metadata;
}
const std::optional<Statistics>& Reader::statistics() const {
  return impl_->statistics;
}
const std::vector<ChunkIndex>& Reader::chunk_indexes() const {
  return impl_->chunk_indexes;
}

Status Reader::read_sequential(const ReadOptions& options, const MessageCallback& callback,
                               ReadReport& report) {
  Impl& r = *impl_;
  const bool summary_metadata = r.summary;
  std::uint64_t offset = kMagicSize;
  std::vector<std::uint8_t> body;
  std::vector<std::uint8_t> records;
  report.valid_end = offset;
  while (offset < r.size) {
    if (r.size - offset < kRecordPrefixSize) {
      report.issues.push_back(r.issue(offset, "file ends inside a record header (truncated)"));
      report.truncated = true;
      break;
    }
    std::vector<std::uint8_t> head;
    USVT_RETURN_IF_ERROR(r.pread_exact(offset, kRecordPrefixSize, head));
    const std::uint8_t op = head[0];
    std::uint64_t len = 0;
    for (int i = 0; i < 8; ++i)
      len |= static_cast<std::uint64_t>(head[1 + static_cast<std::size_t>(i)]) << (8 * i);
    const bool fits = len <= r.size - offset - kRecordPrefixSize;
    if (!known_opcode(op) || !fits) {
      const std::uint64_t next = r.resync(offset + 1);
      if (next >= r.size) {
        report.truncated = true;
        report.issues.push_back(
            r.issue(offset, fits ? "unknown record opcode and no later record boundary found"
                                 : opcode_name(op) + " record of " + std::to_string(len) +
                                       " bytes overruns the end of file (" + std::to_string(r.size - offset) +
                                       " bytes left): truncated"));
        report.bytes_skipped += r.size - offset;
        break;
      }
      report.issues.push_back(r.issue(offset, "damaged record; resumed at byte " + std::to_string(next)));
      report.bytes_skipped += next - offset;
      offset = next;
      continue;
    }
    const std::uint64_t body_at = offset + kRecordPrefixSize;
    const Opcode opcode = static_cast<Opcode>(op);
    if (opcode == Opcode::kDataEnd || opcode == Opcode::kFooter) {
      report.valid_end = offset + kRecordPrefixSize + len;
      break;
    }
    const bool wanted = opcode == Opcode::kSchema || opcode == Opcode::kChannel ||
                        opcode == Opcode::kMessage || opcode == Opcode::kChunk || opcode == Opcode::kMetadata;
    if (wanted) {
      USVT_RETURN_IF_ERROR(r.pread_exact(body_at, static_cast<std::size_t>(len), body));
      detail::ByteSource in(body.data(), body.size());
      bool ok = true;
      switch (opcode) {
        case Opcode::kSchema: {
          Schema x;
          ok = detail::decode_schema(in, x);
          if (ok) r.schemas[x.id] = x;
          break;
        }
        case Opcode::kChannel: {
          Channel x;
          ok = detail::decode_channel(in, x);
          if (ok) r.channels[x.id] = x;
          break;
        }
        case Opcode::kMetadata: {
          Metadata x;
          ok = detail::decode_metadata(in, x);
          if (ok && !summary_metadata) r.metadata.push_back(x);
          break;
        }
        case Opcode::kMessage: {
          Message m;
          ok = detail::decode_message(in, m);
          if (ok && !r.deliver(std::move(m), offset, options, callback, report, nullptr)) return Status::ok();
          break;
        }
        case Opcode::kChunk: {
          ChunkHeader h;
          if (r.decode_chunk(body.data(), body.size(), offset, records, report, &h)) {
            ++report.chunks_read;
            if (h.end_time >= options.start_time && h.start_time <= options.end_time) {
              if (!r.parse_chunk_records(records, offset, options, callback, report, nullptr))
                return Status::ok();
            }
          } else {
            ++report.chunks_skipped;
          }
          break;
        }
        default:
          break;
      }
      if (!ok) report.issues.push_back(r.issue(offset, opcode_name(op) + " record malformed; skipped"));
    }
    offset = body_at + len;
    report.valid_end = offset;
  }
  return Status::ok();
}

namespace {

// A message of a loaded chunk waiting in the indexed read's merge, with its place in the file.
struct PendingMessage {
  Message message;
  std::uint64_t chunk_offset = 0;
  std::size_t index = 0;  // its place among the chunk's messages
};

}  // namespace

Status Reader::read_indexed(const ReadOptions& options, const MessageCallback& callback, ReadReport& report) {
  Impl& r = *impl_;
  if (!r.summary)
    return error(StatusCode::kNotFound, r.path + ": no summary section (run `usvt-record recover`)");
  report.used_index = true;
  std::vector<const ChunkIndex*> chunks;
  for (const auto& c : r.chunk_indexes) {
    if (c.message_end_time < options.start_time || c.message_start_time > options.end_time) continue;
    if (options.channel_filter) {
      bool any = false;
      for (const auto& [id, off] : c.message_index_offsets) {
        const auto ch = r.channels.find(id);
        any = any || (ch != r.channels.end() && options.channel_filter(ch->second));
      }
      if (!any) continue;
    }
    chunks.push_back(&c);
  }
  std::stable_sort(chunks.begin(), chunks.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
    return a->message_start_time < b->message_start_time;
  });
  // Merge: messages of loaded chunks wait until no later chunk can hold an earlier one. Equal log times keep
  // file order (the chunk's offset, then the message's place in it), so a recorder's batch taken at one
  // instant plays back in the order it was recorded.
  std::vector<PendingMessage> pending;
  const auto later = [](const PendingMessage& a, const PendingMessage& b) {  // min-heap
    return std::tie(a.message.log_time, a.chunk_offset, a.index) >
           std::tie(b.message.log_time, b.chunk_offset, b.index);
  };
  auto emit_before = [&](std::uint64_t limit, bool inclusive) {
    while (!pending.empty() && (pending.front().message.log_time < limit ||
                                (inclusive && pending.front().message.log_time == limit))) {
      std::pop_heap(pending.begin(), pending.end(), later);
      Message m = std::move(pending.back().message);
      pending.pop_back();
      ++report.messages;
      if (!callback(r.channels.at(m.channel_id), m)) return false;
    }
    return true;
  };
  std::vector<std::uint8_t> rec;
  std::vector<std::uint8_t> records;
  for (const ChunkIndex* c : chunks) {
    if (!emit_before(c->message_start_time, false)) return Status::ok();
    if (c->chunk_length < kRecordPrefixSize) {
      report.issues.push_back(r.issue(c->chunk_start_offset, "chunk index names an empty chunk"));
      ++report.chunks_skipped;
      continue;
    }
    USVT_RETURN_IF_ERROR(
        r.pread_exact(c->chunk_start_offset, static_cast<std::size_t>(c->chunk_length), rec));
    if (rec[0] != static_cast<std::uint8_t>(Opcode::kChunk)) {
      report.issues.push_back(r.issue(c->chunk_start_offset, "chunk index does not point at a chunk"));
      ++report.chunks_skipped;
      continue;
    }
    if (!r.decode_chunk(rec.data() + kRecordPrefixSize, rec.size() - kRecordPrefixSize, c->chunk_start_offset,
                        records, report)) {
      ++report.chunks_skipped;
      continue;
    }
    ++report.chunks_read;
    std::vector<Message> loaded;
    r.parse_chunk_records(records, c->chunk_start_offset, options, callback, report, &loaded);
    for (std::size_t k = 0; k < loaded.size(); ++k) {
      pending.push_back({std::move(loaded[k]), c->chunk_start_offset, k});
      std::push_heap(pending.begin(), pending.end(), later);
    }
  }
  emit_before(std::numeric_limits<std::uint64_t>::max(), true);
  return Status::ok();
}

Status Reader::read_messages(const ReadOptions& options, const MessageCallback& callback,
                             ReadReport& report) {
  if (impl_->summary) return read_indexed(options, callback, report);
  return read_sequential(options, callback, report);
}

Expected<FileInfo> inspect(const std::string& path) {
  auto reader = Reader::open(path);
  if (!reader) return reader.status();
  FileInfo info;
  info.path = path;
  info.file_size = reader->file_size();
  info.indexed = reader->has_summary();
  std::map<std::uint16_t, TopicInfo> topics;
  info.report.issues = reader->open_issues();
  const Status st = reader->read_messages(
      {},
      [&](const Channel& channel, const Message& m) {
        TopicInfo& t = topics[channel.id];
        if (t.messages == 0) {
          t.channel_id = channel.id;
          t.topic = channel.topic;
          t.message_encoding = channel.message_encoding;
          t.first_log_time = m.log_time;
          t.last_log_time = m.log_time;
        }
        ++t.messages;
        t.bytes += m.data.size();
        t.first_log_time = std::min(t.first_log_time, m.log_time);
        t.last_log_time = std::max(t.last_log_time, m.log_time);
        return true;
      },
      info.report);
  if (!st.is_ok()) return st;
  for (auto& [id, t] : topics) {
    const auto ch = reader->channels().find(id);
    if (ch != reader->channels().end()) {
      const auto sc = reader->schemas().find(ch->second.schema_id);
      if (sc != reader->schemas().end()) t.schema_name = sc->second.name;
    }
    if (info.messages == 0 || t.first_log_time < info.start_time) info.start_time = t.first_log_time;
    info.end_time = std::max(info.end_time, t.last_log_time);
    info.messages += t.messages;
    info.topics.push_back(t);
  }
  info.chunks = info.report.chunks_read;
  info.metadata = reader->metadata();
  return info;
}

Expected<RecoverReport> recover(const std::string& input, const std::string& output,
                                const WriterOptions& options) {
  if (input == output)
    return error(StatusCode::kInvalidArgument, input + ": recover needs a different output file");
  auto reader = Reader::open(input);
  if (!reader) return reader.status();
  WriterOptions wopts = options;
  wopts.split_size_bytes = 0;
  wopts.split_duration_s = 0.0;
  auto writer = Writer::open(output, wopts);
  if (!writer) return writer.status();
  RecoverReport result;
  std::map<std::uint16_t, bool> written_channels;
  std::map<std::uint16_t, bool> written_schemas;
  Status write_status;
  const Status st = reader->read_sequential(
      {},
      [&](const Channel& channel, const Message& m) {
        if (written_channels.count(channel.id) == 0) {
          if (channel.schema_id != 0 && written_schemas.count(channel.schema_id) == 0) {
            const auto sc = reader->schemas().find(channel.schema_id);
            if (sc != reader->schemas().end()) {
              const auto added = writer->add_schema(sc->second);
              if (!added) {
                write_status = added.status();
                return false;
              }
              written_schemas[channel.schema_id] = true;
            }
          }
          Channel copy = channel;
          if (copy.schema_id != 0 && written_schemas.count(copy.schema_id) == 0) copy.schema_id = 0;
          const auto added = writer->add_channel(copy, true);
          if (!added) {
            write_status = added.status();
            return false;
          }
          written_channels[channel.id] = true;
          ++result.channels;
        }
        write_status =
            writer->write(channel.id, m.log_time, m.publish_time, m.data.data(), m.data.size(), m.sequence);
        if (!write_status.is_ok()) return false;
        ++result.messages;
        return true;
      },
      result.read);
  if (!st.is_ok()) return st;
  if (!write_status.is_ok()) return write_status;
  for (const auto& m : reader->metadata())
    USVT_RETURN_IF_ERROR(writer->add_metadata(m));
  USVT_RETURN_IF_ERROR(writer->close());
  return result;
}

}  // namespace usvt::mcap
