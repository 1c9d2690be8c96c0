// The tracker process's persistence (persistence.hpp): a state file or tracks file that cannot be written is
// never silent (the stage's health counts it as an error and by kind), a tracks file that cannot be opened
// stops the start, and a normal run's files resume a restarted tracker.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "persistence.hpp"
#include "usvt/track/tracker.hpp"

using namespace usvt::track;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

std::string temp_path(const std::string& name) {
  return "/tmp/usvt_persistence_test_" + std::to_string(::getpid()) + "_" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::unique_ptr<Tracker> bytetrack() {
  auto tracker = make_tracker(make_preset(TrackerKind::kByteTrack, Preset::kReference));
  REQUIRE(tracker);
  return std::move(*tracker);
}

// Tracks one frame with two confident boxes: the tracker hands out ids.
std::vector<usvt::dataset::TrackRow> track_frame(Tracker& tracker, std::uint32_t frame) {
  FrameInput input;
  input.frame = frame;
  input.detections = {{{100.0, 100.0, 50.0, 40.0}, 0, 0.9}, {{400.0, 120.0, 60.0, 30.0}, 0, 0.9}};
  std::vector<usvt::dataset::TrackRow> rows;
  for (const auto& t : tracker.update(input)) {
    rows.push_back(usvt::dataset::track_row(frame, t));
  }
  return rows;
}

}  // namespace

TEST_CASE("persistence: a state file that cannot be written is logged and counted, and the run goes on",
          "[track]") {
  const std::string not_a_dir = temp_path("plain_file");
  { std::ofstream(not_a_dir) << "x"; }
  // A directory that does not exist, and a file where the directory should be (ENOTDIR; root may write
  // anywhere else, so no read-only directory here).
  for (const std::string& state : {std::string("/nonexistent/usvt/state"), not_a_dir + "/state"}) {
    usvt::runtime::Health health("track");
    Persistence persistence("", state, "run-1", health);
    auto tracker = bytetrack();
    REQUIRE(persistence.start(*tracker, 0));
    const std::uint64_t errors_at_start = health.snapshot().errors;  // ENOTDIR: an unreadable state file
    track_frame(*tracker, 1);
    REQUIRE(tracker->last_id() > 0);
    const auto bytes = persistence.before_publish(*tracker, {"river", 1, 0}, false, kSecond);
    CHECK_FALSE(bytes.empty());  // still published on the topic
    CHECK(health.counter("snapshot_failures") == 1);
    CHECK(health.counter("snapshots_saved") == 0);
    CHECK(health.snapshot().errors == errors_at_start + 1);
  }
  std::remove(not_a_dir.c_str());
}

TEST_CASE("persistence: a tracks file that cannot be opened stops the start; failed writes are counted",
          "[track]") {
  const std::string not_a_dir = temp_path("plain_file2");
  { std::ofstream(not_a_dir) << "x"; }
  for (const std::string& out : {std::string("/nonexistent/usvt/tracks.txt"), not_a_dir + "/tracks.txt"}) {
    usvt::runtime::Health health("track");
    Persistence persistence(out, "", "", health);
    auto tracker = bytetrack();
    CHECK_FALSE(persistence.start(*tracker, 0));
  }
  std::remove(not_a_dir.c_str());

  usvt::runtime::Health health("track");
  Persistence persistence("/dev/full", "", "", health);  // every write fails with ENOSPC
  auto tracker = bytetrack();
  REQUIRE(persistence.start(*tracker, 0));
  persistence.append(track_frame(*tracker, 1), 0);
  CHECK(health.counter("tracks_write_errors") == 1);
  CHECK(health.counter("track_rows_written") == 0);
  CHECK(health.snapshot().errors == 1);
  persistence.sync(0);  // the rows are still queued: tried again, failed again
  CHECK(health.counter("tracks_write_errors") == 2);
  CHECK(persistence.rows_written() == 0);
}

TEST_CASE("persistence: a normal run's tracks and state files resume a restarted tracker", "[track]") {
  const std::string out = temp_path("tracks.txt");
  const std::string state = temp_path("state");
  std::string written;
  std::uint64_t last_id = 0;
  {
    usvt::runtime::Health health("track");
    Persistence persistence(out, state, "run-7", health);
    auto tracker = bytetrack();
    REQUIRE(persistence.start(*tracker, 0));
    CHECK_FALSE(persistence.resumed());
    for (std::uint32_t frame = 1; frame <= 3; ++frame) {
      const auto rows = track_frame(*tracker, frame);
      (void)persistence.before_publish(*tracker, {"river", frame, frame * kSecond}, false, frame * kSecond);
      persistence.append(rows, frame * kSecond);
    }
    persistence.sync(4 * kSecond);
    CHECK(health.counter("snapshots_saved") == 1);  // ids were handed out on frame 1 only
    CHECK(health.counter("snapshot_failures") == 0);
    CHECK(health.counter("tracks_write_errors") == 0);
    CHECK(health.counter("track_rows_written") == persistence.rows_written());
    CHECK(persistence.rows_written() > 0);
    CHECK(health.snapshot().errors == 0);
    written = slurp(out);
    last_id = tracker->last_id();
  }
  usvt::runtime::Health health("track");
  Persistence persistence(out, state, "run-7", health);
  auto tracker = bytetrack();
  REQUIRE(persistence.start(*tracker, 0));
  CHECK(persistence.resumed());
  CHECK(persistence.resumed_sequence() == "river");
  CHECK(persistence.resumed_frame() == 3);  // the newest frame in the tracks file
  CHECK(tracker->last_id() == last_id);
  CHECK(slurp(out) == written);  // appended to, not truncated
  std::remove(out.c_str());
  std::remove(state.c_str());
}
