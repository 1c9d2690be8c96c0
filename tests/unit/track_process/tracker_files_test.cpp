// The tracker process's files: the tracks file appended frame by frame (torn last line cut on reopen, failed
// writes kept and counted, fsync at most once a second), the state file's envelope and atomic replacement
// (every step's failure reported), and the resume-or-fresh decision.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "tracker_files.hpp"

using namespace usvt::track;

namespace {

std::string temp_path(const std::string& name) {
  return "/tmp/usvt_tracker_files_test_" + std::to_string(::getpid()) + "_" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

usvt::dataset::TrackRow row(std::uint32_t frame, int id) {
  usvt::dataset::TrackRow r;
  r.frame = frame;
  r.id = id;
  r.box = {1, 2, 3, 4};
  r.score = 0.5;
  r.class_id = 0;
  return r;
}

constexpr std::int64_t kSecond = 1'000'000'000;

}  // namespace

TEST_CASE("tracks file: rows are on disk after every append, fsync at most once a second", "[track]") {
  const std::string path = temp_path("tracks.txt");
  auto file = TracksFile::open(path, true, 0);
  REQUIRE(file);
  REQUIRE(file->append({row(1, 1), row(1, 2)}, kSecond / 10).is_ok());
  CHECK(slurp(path) == "1,1,1,2,3,4,0.5,1,-1,-1\n1,2,1,2,3,4,0.5,1,-1,-1\n");
  CHECK(file->counters().fsyncs == 0);  // 0.1 s after the open
  REQUIRE(file->append({row(2, 1)}, kSecond / 2).is_ok());
  CHECK(file->counters().fsyncs == 0);
  REQUIRE(file->append({row(3, 1)}, kSecond + kSecond / 10).is_ok());
  CHECK(file->counters().fsyncs == 1);
  REQUIRE(file->append({row(4, 1)}, kSecond + kSecond / 2).is_ok());
  CHECK(file->counters().fsyncs == 1);  // the last one is 0.4 s old
  REQUIRE(file->sync(kSecond + kSecond / 2).is_ok());
  CHECK(file->counters().fsyncs == 2);
  CHECK(file->counters().rows_written == 5);
  std::remove(path.c_str());
}

TEST_CASE("tracks file: reopened to append, it keeps the rows and cuts a torn last line", "[track]") {
  const std::string path = temp_path("torn.txt");
  { std::ofstream(path) << "7,1,1,2,3,4,0.5,1,-1,-1\n8,1,1,2,3,4,0.5,1,-1,-1\n9,3,1,2"; }
  auto file = TracksFile::open(path, false, 0);
  REQUIRE(file);
  CHECK(file->counters().torn_bytes_cut == 7);
  CHECK(file->last_frame_at_open() == 8);
  REQUIRE(file->append({row(9, 4)}, 0).is_ok());
  CHECK(slurp(path) == "7,1,1,2,3,4,0.5,1,-1,-1\n8,1,1,2,3,4,0.5,1,-1,-1\n9,4,1,2,3,4,0.5,1,-1,-1\n");
  SECTION("a fresh open truncates") {
    auto fresh = TracksFile::open(path, true, 0);
    REQUIRE(fresh);
    CHECK(slurp(path).empty());
    CHECK(fresh->last_frame_at_open() == 0);
  }
  SECTION("a file that is only a partial line is emptied") {
    { std::ofstream(path) << "12,3"; }
    auto again = TracksFile::open(path, false, 0);
    REQUIRE(again);
    CHECK(again->counters().torn_bytes_cut == 4);
    CHECK(slurp(path).empty());
  }
  std::remove(path.c_str());
}

TEST_CASE("tracks file: a failed write is reported with the path, counted, and retried", "[track]") {
  auto file = TracksFile::open("/dev/full", false, 0);
  REQUIRE(file);
  const auto s = file->append({row(1, 1)}, 0);
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("/dev/full") && Catch::Contains("write"));
  CHECK(file->counters().write_errors == 1);
  CHECK(file->counters().rows_written == 0);
  CHECK_FALSE(file->append({row(2, 1)}, 0).is_ok());  // both rows still waiting
  CHECK(file->counters().write_errors == 2);
  CHECK(file->counters().rows_dropped == 0);
  const auto missing = TracksFile::open("/nonexistent/dir/tracks.txt", true, 0);
  REQUIRE_FALSE(missing);
  CHECK_THAT(missing.status().message(), Catch::Contains("/nonexistent/dir/tracks.txt"));
  // A file where the directory should be (ENOTDIR, which root gets too).
  const std::string plain = temp_path("plain");
  { std::ofstream(plain) << "x"; }
  for (const bool fresh : {true, false}) {
    const auto under_file = TracksFile::open(plain + "/tracks.txt", fresh, 0);
    REQUIRE_FALSE(under_file);
    CHECK(under_file.status().code() == usvt::StatusCode::kIoError);
    CHECK_THAT(under_file.status().message(),
               Catch::Contains(plain + "/tracks.txt") && Catch::Contains(std::strerror(ENOTDIR)));
  }
  std::remove(plain.c_str());
}

TEST_CASE("state file: the envelope round trips; a bare snapshot is still read", "[track]") {
  TrackerState state{"4242-17", "wide_river", 131, 1700000000123456789, {0, 1, 2, 10, 255}, true};
  const auto decoded = decode_state(encode_state(state));
  REQUIRE(decoded);
  CHECK(decoded->enveloped);
  CHECK(decoded->run_id == "4242-17");
  CHECK(decoded->sequence == "wide_river");
  CHECK(decoded->frame == 131);
  CHECK(decoded->stamp_ns == 1700000000123456789);
  CHECK(decoded->snapshot == state.snapshot);
  const auto bare = decode_state({9, 8, 7});
  REQUIRE(bare);
  CHECK_FALSE(bare->enveloped);
  CHECK(bare->snapshot == std::vector<std::uint8_t>{9, 8, 7});
  auto damaged = encode_state(state);
  damaged.resize(30);  // inside the envelope
  CHECK_FALSE(decode_state(damaged));
}

TEST_CASE("state file: replaced atomically; a failed step names itself and leaves the old file", "[track]") {
  const std::string path = temp_path("state");
  REQUIRE(replace_file(path, {1, 2, 3}, true).is_ok());
  REQUIRE(replace_file(path, {4, 5}, false).is_ok());
  auto read = read_whole_file(path);
  REQUIRE(read);
  REQUIRE(read->has_value());
  CHECK(**read == std::vector<std::uint8_t>{4, 5});
  CHECK_FALSE(read_whole_file(path + ".tmp")->has_value());
  SECTION("the rename fails: the target is a directory") {
    const std::string dir = temp_path("state_dir");
    REQUIRE(::mkdir(dir.c_str(), 0755) == 0);
    const auto s = replace_file(dir, {1}, false);
    REQUIRE_FALSE(s.is_ok());
    CHECK_THAT(s.message(), Catch::Contains("rename to " + dir));
    CHECK_FALSE(read_whole_file(dir + ".tmp")->has_value());  // the temporary is removed
    ::rmdir(dir.c_str());
  }
  SECTION("the temporary cannot be created") {
    const auto s = replace_file("/nonexistent/dir/state", {1}, true);
    REQUIRE_FALSE(s.is_ok());
    CHECK_THAT(s.message(), Catch::Contains("/nonexistent/dir/state.tmp: create"));
  }
  SECTION("a file where the directory should be") {
    const std::string plain = temp_path("plain_state");
    { std::ofstream(plain) << "x"; }
    const auto s = replace_file(plain + "/state", {1}, true);
    REQUIRE_FALSE(s.is_ok());
    CHECK(s.code() == usvt::StatusCode::kIoError);
    CHECK_THAT(s.message(),
               Catch::Contains(plain + "/state.tmp: create") && Catch::Contains(std::strerror(ENOTDIR)));
    CHECK(slurp(plain) == "x");
    std::remove(plain.c_str());
  }
  std::remove(path.c_str());
}

TEST_CASE("state file: the start decision", "[track]") {
  using Mode = StartDecision::Mode;
  using File = usvt::Expected<std::optional<std::vector<std::uint8_t>>>;
  const auto state_of = [](const std::string& run) {
    return File(std::optional<std::vector<std::uint8_t>>(encode_state({run, "s", 5, 0, {1}, true})));
  };
  CHECK(decide_start(File(std::optional<std::vector<std::uint8_t>>()), "r1").mode == Mode::kFresh);
  CHECK(decide_start(state_of("r1"), "r1").mode == Mode::kResume);
  CHECK(decide_start(state_of("r1"), "r1").state.frame == 5);
  CHECK(decide_start(state_of("r0"), "r1").mode == Mode::kFresh);  // a new run with the same file names
  CHECK_THAT(decide_start(state_of("r0"), "r1").why, Catch::Contains("of run r0"));
  CHECK(decide_start(state_of("r0"), "").mode == Mode::kResume);  // systemd: no run id, always resume
  CHECK(decide_start(File(std::optional<std::vector<std::uint8_t>>({1, 2})), "").mode == Mode::kResume);
  auto damaged = encode_state({"r1", "s", 5, 0, {1}, true});
  damaged.resize(25);
  CHECK(decide_start(File(std::optional<std::vector<std::uint8_t>>(damaged)), "r1").mode ==
        Mode::kFreshKeepOld);
  CHECK(decide_start(File(usvt::error(usvt::StatusCode::kIoError, "x: read: EIO")), "r1").mode ==
        Mode::kFreshKeepOld);
}

TEST_CASE("move aside: an old tracks file gets the first free .N name", "[track]") {
  const std::string path = temp_path("old.txt");
  CHECK(move_aside(path)->empty());  // nothing to move
  { std::ofstream(path) << "a\n"; }
  { std::ofstream(path + ".1") << "b\n"; }
  const auto moved = move_aside(path);
  REQUIRE(moved);
  CHECK(*moved == path + ".2");
  CHECK(slurp(path + ".2") == "a\n");
  CHECK_FALSE(read_whole_file(path)->has_value());
  std::remove((path + ".1").c_str());
  std::remove((path + ".2").c_str());
}
