#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "usvt/mcap/reader.hpp"
#include "usvt/mcap/writer.hpp"

namespace {

using usvt::mcap::Channel;
using usvt::mcap::Message;
using usvt::mcap::ReadReport;

std::string temp_path(const std::string& name) {
  return "/tmp/usvt_mcap_test_" + std::to_string(::getpid()) + "_" + name;
}

std::vector<std::uint8_t> payload(std::uint64_t i, std::size_t size) {
  std::vector<std::uint8_t> p(size);
  for (std::size_t k = 0; k < size; ++k)
    p[k] = static_cast<std::uint8_t>((i * 131 + k * 7) & 0xFF);
  return p;
}

struct Written {
  std::uint16_t channel;
  std::uint64_t log_time;
  std::vector<std::uint8_t> data;
};

// Two channels, `count` messages alternating, log times 1 ms apart starting at 1e9 ns.
std::vector<Written> write_file(const std::string& path, std::size_t count,
                                usvt::mcap::WriterOptions options) {
  auto writer = usvt::mcap::Writer::open(path, options);
  REQUIRE(writer);
  const auto schema =
      writer->add_schema({0, "usvt::msg::Thing", "omgidl", "module usvt { struct Thing { long a; }; };"});
  REQUIRE(schema);
  const auto a = writer->add_channel({0, *schema, "usvt/a", "cdr", {{"qos", "reliable"}}});
  const auto b = writer->add_channel({0, *schema, "usvt/b", "cdr", {}});
  REQUIRE(a);
  REQUIRE(b);
  REQUIRE(writer->add_metadata({"recording", {{"host", "test"}}}).is_ok());
  std::vector<Written> written;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint16_t ch = (i % 2 == 0) ? *a : *b;
    const std::uint64_t t = 1000000000ULL + i * 1000000ULL;
    auto data = payload(i, 10 + i % 13);
    REQUIRE(writer->write(ch, t, t - 10, data.data(), data.size(), static_cast<std::uint32_t>(i)).is_ok());
    written.push_back({ch, t, std::move(data)});
  }
  REQUIRE(writer->close().is_ok());
  return written;
}

std::vector<Message> read_all(usvt::mcap::Reader& reader, bool indexed, ReadReport& report) {
  std::vector<Message> out;
  auto cb = [&](const Channel&, const Message& m) {
    out.push_back(m);
    return true;
  };
  const usvt::Status st =
      indexed ? reader.read_indexed({}, cb, report) : reader.read_sequential({}, cb, report);
  REQUIRE(st.is_ok());
  return out;
}

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes, std::size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}

}  // namespace

TEST_CASE("crc32 matches the standard check value", "[mcap]") {
  const std::string check = "123456789";
  CHECK(usvt::mcap::crc32(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()) == 0xCBF43926U);
  // A running CRC over two halves equals the CRC of the whole.
  const auto* p = reinterpret_cast<const std::uint8_t*>(check.data());
  CHECK(usvt::mcap::crc32(p + 4, 5, usvt::mcap::crc32(p, 4)) == 0xCBF43926U);
}

TEST_CASE("written messages read back identically, indexed and sequential", "[mcap]") {
  const std::string path = temp_path("roundtrip.mcap");
  usvt::mcap::WriterOptions options;
  options.chunk_size_bytes = 300;
  const auto written = write_file(path, 200, options);
  auto reader = usvt::mcap::Reader::open(path);
  REQUIRE(reader);
  REQUIRE(reader->has_summary());
  REQUIRE(reader->statistics().has_value());
  CHECK(reader->statistics()->message_count == 200);
  CHECK(reader->statistics()->channel_count == 2);
  CHECK(reader->statistics()->chunk_count == reader->chunk_indexes().size());
  CHECK(reader->chunk_indexes().size() > 5);
  REQUIRE(reader->metadata().size() == 1);
  CHECK(reader->metadata()[0].entries.at("host") == "test");
  CHECK(reader->channels().at(0).metadata.at("qos") == "reliable");

  for (const bool indexed : {true, false}) {
    ReadReport report;
    const auto got = read_all(*reader, indexed, report);
    CHECK(report.issues.empty());
    REQUIRE(got.size() == written.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      CHECK(got[i].channel_id == written[i].channel);
      CHECK(got[i].log_time == written[i].log_time);
      CHECK(got[i].publish_time == written[i].log_time - 10);
      CHECK(got[i].sequence == i);
      CHECK(got[i].data == written[i].data);
    }
  }
  std::remove(path.c_str());
}

TEST_CASE("indexed read seeks to a start time and filters channels", "[mcap]") {
  const std::string path = temp_path("seek.mcap");
  usvt::mcap::WriterOptions options;
  options.chunk_size_bytes = 200;
  write_file(path, 100, options);
  auto reader = usvt::mcap::Reader::open(path);
  REQUIRE(reader);
  usvt::mcap::ReadOptions read;
  read.start_time = 1000000000ULL + 50 * 1000000ULL;
  read.channel_filter = [](const Channel& c) { return c.topic == "usvt/a"; };
  ReadReport report;
  std::vector<std::uint64_t> times;
  REQUIRE(reader
              ->read_indexed(
                  read,
                  [&](const Channel&, const Message& m) {
                    times.push_back(m.log_time);
                    return true;
                  },
                  report)
              .is_ok());
  REQUIRE(times.size() == 25);  // messages 50, 52, ..., 98
  CHECK(times.front() == read.start_time);
  CHECK(report.chunks_read < reader->chunk_indexes().size());  // earlier chunks never loaded
  std::remove(path.c_str());
}

TEST_CASE("indexed read keeps file order for messages with equal log times, within and across chunks",
          "[mcap]") {
  // A recorder takes a batch of samples at one instant and gives them one log time: frames 32 and 33 must
  // play back as 32, 33. Groups of 1-7 messages share a log time on two channels; small chunks split groups.
  const std::string path = temp_path("equal_times.mcap");
  usvt::mcap::WriterOptions options;
  options.chunk_size_bytes = 120;
  auto writer = usvt::mcap::Writer::open(path, options);
  REQUIRE(writer);
  const auto schema =
      writer->add_schema({0, "usvt::msg::Thing", "omgidl", "module usvt { struct T { long a; }; };"});
  REQUIRE(schema);
  const auto a = writer->add_channel({0, *schema, "usvt/a", "cdr", {}});
  const auto b = writer->add_channel({0, *schema, "usvt/b", "cdr", {}});
  REQUIRE(a);
  REQUIRE(b);
  std::uint32_t next = 0;
  std::uint64_t t = 1000000000ULL;
  for (std::uint32_t group = 0; group < 60; ++group, t += 1000000ULL) {
    for (std::uint32_t k = 0; k < 1 + (group * 5) % 7; ++k, ++next) {
      const auto data = payload(next, 12);
      REQUIRE(writer->write(next % 3 == 0 ? *b : *a, t, t, data.data(), data.size(), next).is_ok());
    }
  }
  REQUIRE(writer->close().is_ok());
  auto reader = usvt::mcap::Reader::open(path);
  REQUIRE(reader);
  REQUIRE(reader->has_summary());
  CHECK(reader->chunk_indexes().size() > 20);
  ReadReport report;
  const auto got = read_all(*reader, true, report);
  CHECK(report.issues.empty());
  REQUIRE(got.size() == next);
  std::vector<std::uint32_t> sequences;
  for (const auto& m : got)
    sequences.push_back(m.sequence);
  std::vector<std::uint32_t> expected(next);
  for (std::uint32_t i = 0; i < next; ++i)
    expected[i] = i;
  CHECK(sequences == expected);
  std::remove(path.c_str());
}

TEST_CASE("a file without the magic is rejected naming file and offset", "[mcap]") {
  const std::string path = temp_path("nomagic.mcap");
  put_bytes(path, std::vector<std::uint8_t>(64, 0x42), 64);
  const auto reader = usvt::mcap::Reader::open(path);
  REQUIRE_FALSE(reader);
  CHECK(reader.status().code() == usvt::StatusCode::kParseError);
  CHECK(reader.status().message().find(path + ":0:") != std::string::npos);
  std::remove(path.c_str());
}

TEST_CASE("truncation at every byte offset never crashes and recover keeps every complete chunk", "[mcap]") {
  const std::string path = temp_path("full.mcap");
  const std::string cut = temp_path("cut.mcap");
  const std::string fixed = temp_path("fixed.mcap");
  usvt::mcap::WriterOptions options;
  options.chunk_size_bytes = 150;
  write_file(path, 30, options);
  const auto bytes = file_bytes(path);
  auto full = usvt::mcap::Reader::open(path);
  REQUIRE(full);
  const auto chunks = full->chunk_indexes();
  REQUIRE(chunks.size() >= 4);

  for (std::size_t n = 0; n < bytes.size(); ++n) {
    put_bytes(cut, bytes, n);
    auto reader = usvt::mcap::Reader::open(cut);
    if (n < usvt::mcap::kMagicSize) {
      REQUIRE_FALSE(reader);
      continue;
    }
    REQUIRE(reader);
    CHECK_FALSE(reader->has_summary());  // the footer is the last thing written
    // Messages in complete chunks, counted by reading the full file's chunks that end before the cut.
    ReadReport full_report;
    std::uint64_t in_complete = 0;
    for (const auto& c : chunks) {
      if (c.chunk_start_offset + c.chunk_length > n) continue;
      usvt::mcap::ReadOptions window;
      window.start_time = c.message_start_time;
      window.end_time = c.message_end_time;
      REQUIRE(full->read_indexed(
                      window,
                      [&](const Channel&, const Message&) {
                        ++in_complete;
                        return true;
                      },
                      full_report)
                  .is_ok());
    }
    const std::uint64_t expected = in_complete;
    usvt::mcap::WriterOptions no_sync;
    no_sync.fsync_chunks = false;  // thousands of files: durability is not under test here
    const auto recovered = usvt::mcap::recover(cut, fixed, no_sync);
    REQUIRE(recovered);
    CHECK(recovered->messages == expected);
    auto again = usvt::mcap::Reader::open(fixed);
    REQUIRE(again);
    CHECK(again->has_summary());
    CHECK(again->statistics()->message_count == expected);
  }
  std::remove(path.c_str());
  std::remove(cut.c_str());
  std::remove(fixed.c_str());
}

TEST_CASE("a corrupt chunk is skipped with its offset and the rest stays readable", "[mcap]") {
  const std::string path = temp_path("corrupt.mcap");
  usvt::mcap::WriterOptions options;
  options.chunk_size_bytes = 200;
  write_file(path, 60, options);
  auto bytes = file_bytes(path);
  std::vector<usvt::mcap::ChunkIndex> chunks;
  {
    auto reader = usvt::mcap::Reader::open(path);
    REQUIRE(reader);
    chunks = reader->chunk_indexes();
  }
  REQUIRE(chunks.size() >= 3);
  const auto& victim = chunks[1];

  SECTION("payload byte flipped: CRC mismatch") {
    bytes[victim.chunk_start_offset + victim.chunk_length - 5] ^= 0xFF;
    put_bytes(path, bytes, bytes.size());
    auto reader = usvt::mcap::Reader::open(path);
    REQUIRE(reader);
    for (const bool indexed : {true, false}) {
      ReadReport report;
      const auto got = read_all(*reader, indexed, report);
      CHECK(report.chunks_skipped == 1);
      REQUIRE(report.issues.size() == 1);
      CHECK(report.issues[0].offset == victim.chunk_start_offset);
      CHECK(report.issues[0].to_string().find("CRC") != std::string::npos);
      CHECK(got.size() < 60);
      CHECK(got.size() > 40);
    }
  }
  SECTION("record length destroyed: the reader resynchronises at the next chunk") {
    for (int i = 1; i <= 8; ++i)
      bytes[victim.chunk_start_offset + static_cast<std::size_t>(i)] = 0xEE;
    put_bytes(path, bytes, bytes.size());
    // Drop the footer too so the sequential path has to find its way.
    put_bytes(path, bytes,
              static_cast<std::size_t>(chunks.back().chunk_start_offset + chunks.back().chunk_length));
    auto reader = usvt::mcap::Reader::open(path);
    REQUIRE(reader);
    REQUIRE_FALSE(reader->has_summary());
    ReadReport report;
    const auto got = read_all(*reader, false, report);
    REQUIRE_FALSE(report.issues.empty());
    CHECK(report.issues[0].offset == victim.chunk_start_offset);
    CHECK(report.bytes_skipped >= victim.chunk_length);
    CHECK(got.size() > 40);
    CHECK(got.back().log_time == 1000000000ULL + 59 * 1000000ULL);  // the last chunk was reached
  }
  std::remove(path.c_str());
}

TEST_CASE("an open chunk older than the configured duration is closed and on disk", "[mcap]") {
  const std::string path = temp_path("crashsafe.mcap");
  usvt::mcap::WriterOptions options;
  options.chunk_max_duration_s = 1.0;
  auto writer = usvt::mcap::Writer::open(path, options);
  REQUIRE(writer);
  const auto ch = writer->add_channel({0, 0, "usvt/x", "cdr", {}});
  REQUIRE(ch);
  const auto data = payload(1, 32);
  REQUIRE(writer->write(*ch, 5, 5, data.data(), data.size()).is_ok());
  const auto count_on_disk = [&] {
    auto reader = usvt::mcap::Reader::open(path);
    REQUIRE(reader);
    ReadReport report;
    return read_all(*reader, false, report).size();
  };
  REQUIRE(writer->poll(std::chrono::steady_clock::now()).is_ok());
  CHECK(count_on_disk() == 0);  // still in the open chunk
  REQUIRE(writer->poll(std::chrono::steady_clock::now() + std::chrono::milliseconds(1100)).is_ok());
  CHECK(count_on_disk() == 1);
  CHECK(writer->counters().chunks == 1);
  REQUIRE(writer->close().is_ok());
  std::remove(path.c_str());
}

TEST_CASE("splitting by size and duration writes numbered, complete files", "[mcap]") {
  const std::string path = temp_path("split.mcap");
  usvt::mcap::WriterOptions options;
  options.chunk_size_bytes = 256;
  SECTION("size") {
    options.split_size_bytes = 2048;
  }
  SECTION("duration") {
    options.split_duration_s = 0.05;
  }  // 50 messages per file at 1 ms spacing
  auto writer = usvt::mcap::Writer::open(path, options);
  REQUIRE(writer);
  const auto schema = writer->add_schema({0, "T", "omgidl", "struct T { long a; };"});
  REQUIRE(schema);
  const auto ch = writer->add_channel({0, *schema, "usvt/s", "cdr", {}});
  REQUIRE(ch);
  for (std::uint64_t i = 0; i < 300; ++i) {
    const auto data = payload(i, 40);
    REQUIRE(writer->write(*ch, 1000000ULL * i, 0, data.data(), data.size()).is_ok());
  }
  REQUIRE(writer->close().is_ok());
  const auto files = writer->files();
  REQUIRE(files.size() > 2);
  CHECK(files[0] == temp_path("split_0000.mcap"));
  std::uint64_t total = 0;
  for (const auto& f : files) {
    auto reader = usvt::mcap::Reader::open(f);
    REQUIRE(reader);
    REQUIRE(reader->has_summary());
    CHECK(reader->channels().size() == 1);
    CHECK(reader->schemas().size() == 1);
    total += reader->statistics()->message_count;
    std::remove(f.c_str());
  }
  CHECK(total == 300);
}

TEST_CASE("compressed chunks round trip", "[mcap]") {
  for (const auto compression : {usvt::mcap::Compression::kZstd, usvt::mcap::Compression::kLz4}) {
    if (!usvt::mcap::compression_available(compression)) continue;
    const std::string path =
        temp_path(std::string("compressed_") + usvt::mcap::to_string(compression) + ".mcap");
    usvt::mcap::WriterOptions options;
    options.compression = compression;
    options.chunk_size_bytes = 1000;
    const auto written = write_file(path, 100, options);
    auto reader = usvt::mcap::Reader::open(path);
    REQUIRE(reader);
    CHECK(reader->chunk_indexes().front().compression == usvt::mcap::to_string(compression));
    ReadReport report;
    const auto got = read_all(*reader, true, report);
    REQUIRE(got.size() == written.size());
    CHECK(got.back().data == written.back().data);
    std::remove(path.c_str());
  }
}
