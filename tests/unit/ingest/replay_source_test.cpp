#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <tuple>

#include "sequence_fixture.hpp"
#include "usvt/ingest/replay_source.hpp"

using usvt::ingest::EndOfSequence;
using usvt::ingest::ReplayEvent;
using usvt::ingest::ReplayOptions;
using usvt::ingest::ReplaySource;
namespace fixture = usvt::ingest::testing;

namespace {

std::vector<ReplayEvent> drain(ReplaySource& source) {
  std::vector<ReplayEvent> events;
  while (auto event = source.next())
    events.push_back(std::move(*event));
  return events;
}

std::vector<ReplayEvent> replay(const usvt::dataset::SequencePaths& paths,
                                const ReplayOptions& options = {}) {
  auto source = ReplaySource::open(paths, options);
  REQUIRE(source);
  return drain(**source);
}

// (kind, stamp, frame) of every event: what determinism is checked on.
std::vector<std::tuple<std::size_t, std::int64_t, std::uint32_t>> signature(
    const std::vector<ReplayEvent>& events) {
  std::vector<std::tuple<std::size_t, std::int64_t, std::uint32_t>> out;
  for (const auto& e : events) {
    std::uint32_t frame = 0;
    if (const auto* c = std::get_if<usvt::CameraFrame>(&e)) frame = c->frame;
    if (const auto* r = std::get_if<usvt::RadarScan>(&e)) frame = r->frame;
    out.emplace_back(e.index(), usvt::ingest::stamp_of(e), frame);
  }
  return out;
}

std::size_t count_kind(const std::vector<ReplayEvent>& events, std::size_t index) {
  return static_cast<std::size_t>(
      std::count_if(events.begin(), events.end(), [&](const ReplayEvent& e) { return e.index() == index; }));
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

}  // namespace

TEST_CASE("replay merges all sensors in time order and ends with an end-of-sequence marker",
          "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("order"), {});
  const auto events = replay(seq.paths);
  REQUIRE(!events.empty());
  CHECK(count_kind(events, 0) == seq.jpegs.size());
  CHECK(count_kind(events, 1) == seq.radar.size());
  CHECK(count_kind(events, 2) == seq.gps.size());
  CHECK(count_kind(events, 3) == seq.imu.size());
  REQUIRE(std::holds_alternative<EndOfSequence>(events.back()));
  const auto& end = std::get<EndOfSequence>(events.back());
  CHECK(end.final);
  CHECK(end.last_frame == 10);
  CHECK(end.camera_frames == 10);
  CHECK(end.radar_scans == 9);
  CHECK(end.stamp_ns == usvt::ingest::stamp_of(events[events.size() - 2]));
  std::size_t ties = 0;
  for (std::size_t i = 1; i + 1 < events.size(); ++i) {
    const std::int64_t previous = usvt::ingest::stamp_of(events[i - 1]);
    const std::int64_t current = usvt::ingest::stamp_of(events[i]);
    REQUIRE(previous <= current);
    if (previous == current) {
      ++ties;
      CHECK(events[i - 1].index() < events[i].index());  // camera, radar, GPS, IMU
    }
  }
  CHECK(ties == 10);  // every camera frame shares its stamp with an IMU sample
  // Radar stamps come from the CSVs, camera stamps from timestamps.csv.
  const auto& first_radar =
      *std::find_if(events.begin(), events.end(), [](const ReplayEvent& e) { return e.index() == 1; });
  CHECK(std::get<usvt::RadarScan>(first_radar).stamp_ns == seq.radar[0].stamp_ns);
  CHECK(std::get<usvt::RadarScan>(first_radar).points.size() == 5);
  CHECK(std::get<usvt::RadarScan>(first_radar).sequence == "seq01");
}

TEST_CASE("replay gives the same events in the same order on every run", "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("determinism"), {});
  ReplayOptions threaded;
  threaded.read_ahead = 3;
  ReplayOptions inline_reads;
  inline_reads.read_ahead = 0;
  const auto a = signature(replay(seq.paths, threaded));
  const auto b = signature(replay(seq.paths, threaded));
  const auto c = signature(replay(seq.paths, inline_reads));
  CHECK(a == b);
  CHECK(a == c);
}

TEST_CASE("camera frames carry the JPEG bytes exactly as on disk", "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("bytes"), {});
  const auto events = replay(seq.paths);
  std::size_t checked = 0;
  for (const auto& e : events) {
    if (const auto* frame = std::get_if<usvt::CameraFrame>(&e)) {
      REQUIRE(frame->frame >= 1);
      CHECK(frame->data == seq.jpegs[frame->frame - 1]);
      CHECK(frame->stamp_ns == seq.camera_stamps[frame->frame - 1]);
      CHECK(frame->width_px == 64);
      CHECK(frame->height_px == 48);
      CHECK(frame->encoding == usvt::ImageEncoding::kJpeg);
      ++checked;
    }
  }
  CHECK(checked == 10);
}

TEST_CASE("without camera pixels, frames come from seqinfo.ini and the stamps, no image read",
          "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("no_pixels"), {});
  const auto with_images = replay(seq.paths);
  // A dataset as public detections are shipped: no images at all.
  for (std::uint32_t f = 1; f <= seq.info.seq_length; ++f)
    std::filesystem::remove(seq.paths.image_in(seq.info, f));
  ReplayOptions options;
  options.camera_pixels = false;
  auto source = ReplaySource::open(seq.paths, options);
  REQUIRE(source);
  const auto events = drain(**source);
  CHECK(signature(events) == signature(with_images));
  std::size_t frames = 0;
  for (const auto& e : events) {
    if (const auto* frame = std::get_if<usvt::CameraFrame>(&e)) {
      CHECK(frame->data.empty());
      CHECK(frame->sequence == "seq01");
      CHECK(frame->stamp_ns == seq.camera_stamps[frame->frame - 1]);
      CHECK(frame->width_px == 64);
      CHECK(frame->height_px == 48);
      ++frames;
    }
  }
  CHECK(frames == 10);
  const auto counters = (*source)->counters();
  CHECK(counters.missing_files == 0);
  CHECK(counters.bytes_read == 0);
  CHECK(counters.camera_frames == 10);
  // With pixels, the same dataset skips every frame (and says so per frame).
  CHECK(count_kind(replay(seq.paths), 0) == 0);
}

TEST_CASE("corrupt JPEGs, corrupt CSV rows and missing files are counted and skipped", "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("corrupt"), {});
  const auto& info = seq.info;
  // Frame 2 truncated, frame 3 not a JPEG at all, frame 5 deleted.
  auto truncated = seq.jpegs[1];
  truncated.resize(truncated.size() / 2);
  REQUIRE(usvt::dataset::write_file_bytes(seq.paths.image_in(info, 2), truncated).is_ok());
  write_text(seq.paths.image_in(info, 3), "this is not a jpeg");
  std::filesystem::remove(seq.paths.image_in(info, 5));
  // Radar frame 6: one corrupt row among good ones; frame 7: no header at all.
  {
    std::ifstream in(seq.paths.radar(6));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text += "1700000000.5,not,a,number,row\n";
    write_text(seq.paths.radar(6), text);
  }
  write_text(seq.paths.radar(7), "");
  // GPS: a row with a bad latitude.
  {
    std::ifstream in(seq.paths.gps);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text += "1700000000.9,north,121.0,9,4.0,0,0,0,0\n";
    write_text(seq.paths.gps, text);
  }

  ReplayOptions options;
  options.read_ahead = 0;  // so the file removed below is gone before it is read
  auto source = ReplaySource::open(seq.paths, options);
  REQUIRE(source);
  std::filesystem::remove(seq.paths.radar(9));
  const auto events = drain(**source);
  const auto counters = (*source)->counters();
  CHECK(counters.corrupt_images == 2);
  CHECK(counters.missing_files == 2);  // image 5, radar 9
  CHECK(counters.bad_files == 1);      // radar 7
  CHECK(counters.bad_rows >= 2);       // radar 6 row, GPS row
  CHECK(counters.camera_frames == 7);
  CHECK(counters.radar_scans == 7);  // 9 files, minus 7 and 9
  CHECK(count_kind(events, 0) == 7);
  CHECK(count_kind(events, 1) == 7);
  CHECK(std::holds_alternative<EndOfSequence>(events.back()));
  const auto health = usvt::ingest::health_counters(counters);
  CHECK(std::find(health.begin(), health.end(),
                  std::make_pair(std::string("replay_corrupt_images"), std::uint64_t{2})) != health.end());
}

TEST_CASE("start offset and duration select a window of the sequence", "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("window"), {});
  ReplayOptions options;
  options.start_offset_s = 0.2;
  options.duration_s = 0.5;
  auto source = ReplaySource::open(seq.paths, options);
  REQUIRE(source);
  CHECK((*source)->plan().camera_frames == 5);
  const auto events = drain(**source);
  const std::int64_t begin = seq.camera_stamps[0] + 200'000'000;
  const std::int64_t end = begin + 500'000'000;
  for (std::size_t i = 0; i + 1 < events.size(); ++i) {
    CHECK(usvt::ingest::stamp_of(events[i]) >= begin);
    CHECK(usvt::ingest::stamp_of(events[i]) < end);
  }
  CHECK(count_kind(events, 0) == 5);  // frames 3..7
  CHECK(std::get<usvt::CameraFrame>(events.front()).frame == 3);
}

TEST_CASE("looping adds the sequence period so stamps keep increasing", "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("loop"), {});
  ReplayOptions options;
  options.passes = 3;
  const auto events = replay(seq.paths, options);
  CHECK(count_kind(events, 0) == 30);
  CHECK(count_kind(events, 4) == 3);
  std::vector<const EndOfSequence*> ends;
  for (const auto& e : events) {
    if (const auto* end = std::get_if<EndOfSequence>(&e)) ends.push_back(end);
  }
  REQUIRE(ends.size() == 3);
  CHECK_FALSE(ends[0]->final);
  CHECK(ends[2]->final);
  CHECK(ends[1]->pass == 1);
  std::int64_t previous = 0;
  for (const auto& e : events) {
    if (std::holds_alternative<EndOfSequence>(e)) continue;
    CHECK(usvt::ingest::stamp_of(e) > previous - 1);
    previous = usvt::ingest::stamp_of(e);
  }
  // The last sample of pass 0 is the IMU at start + 980 ms; the period is that plus one frame (100 ms).
  std::vector<std::int64_t> camera_stamps;
  for (const auto& e : events) {
    if (const auto* c = std::get_if<usvt::CameraFrame>(&e); c && c->frame == 1)
      camera_stamps.push_back(c->stamp_ns);
  }
  REQUIRE(camera_stamps.size() == 3);
  CHECK(camera_stamps[1] - camera_stamps[0] == 1'080'000'000);
  CHECK(camera_stamps[2] - camera_stamps[1] == 1'080'000'000);
}

TEST_CASE("a sample earlier than its stream's previous one is skipped", "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("out_of_order"), {});
  auto imu = seq.imu;
  std::swap(imu[10].stamp_ns, imu[11].stamp_ns);
  REQUIRE(usvt::dataset::write_imu_csv(seq.paths.imu, imu).is_ok());
  auto source = ReplaySource::open(seq.paths);
  REQUIRE(source);
  const auto events = drain(**source);
  CHECK((*source)->counters().out_of_order == 1);
  CHECK(count_kind(events, 3) == seq.imu.size() - 1);
}

TEST_CASE("camera stamps are derived from the radar clock when there is no timestamps file",
          "[ingest][replay]") {
  fixture::SequenceSpec spec;
  spec.write_timestamps = false;
  spec.radar_delay_ns = 0;
  const auto seq = fixture::write_sequence(fixture::fresh_dir("derived"), spec);
  const auto events = replay(seq.paths);
  for (const auto& e : events) {
    if (const auto* c = std::get_if<usvt::CameraFrame>(&e))
      CHECK(c->stamp_ns == seq.camera_stamps[c->frame - 1]);
  }
}

TEST_CASE("a sequence that does not exist is an error naming it", "[ingest][replay]") {
  const std::string root = fixture::fresh_dir("missing");
  const auto paths = usvt::dataset::SequencePaths::make(root, usvt::dataset::Split::kTest, "nope");
  auto source = ReplaySource::open(paths);
  REQUIRE_FALSE(source);
  CHECK(source.status().message().find("nope") != std::string::npos);
}

TEST_CASE("only the selected streams are replayed", "[ingest][replay]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("streams"), {});
  ReplayOptions options;
  options.streams.camera = false;
  options.streams.imu = false;
  const auto events = replay(seq.paths, options);
  CHECK(count_kind(events, 0) == 0);
  CHECK(count_kind(events, 3) == 0);
  CHECK(count_kind(events, 1) == 9);
  CHECK(count_kind(events, 2) == seq.gps.size());
}
