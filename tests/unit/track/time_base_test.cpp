// Time base seconds: the clock runs on the sensor stamps, dropped frames and lower frame rates keep ids, and
// lifetimes are in seconds; time base frames keeps the reference semantics.
#include <catch2/catch.hpp>

#include <map>
#include <random>
#include <set>

#include "test_util.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

namespace {

constexpr double kCameraHz = 30.0;

// Five boats crossing the image at different speeds [px per 30 Hz frame], boxes jittered (fixed seed).
struct Scene {
  std::vector<usvt::Detection> at(std::uint32_t frame, std::mt19937& rng) const {
    std::normal_distribution<double> jitter(0.0, 0.8);
    std::vector<usvt::Detection> dets;
    for (int k = 0; k < 5; ++k) {
      const double speed = 2.0 + 1.5 * k;
      const double x = 50.0 + 150.0 * k + speed * frame;
      const double y = 300.0 + 60.0 * k;
      const double w = 40.0 + 8.0 * k;
      dets.push_back(det(x + jitter(rng), y + jitter(rng), w, 0.5 * w, 0.9, 0));
    }
    return dets;
  }
};

// Which track ids each scene object got (object = index of the detection nearest in y), over the frames
// given.
std::map<int, std::set<std::uint64_t>> ids_per_object(Tracker& tracker,
                                                      const std::vector<std::uint32_t>& frames, bool stamps) {
  Scene scene;
  std::mt19937 rng(7);
  std::map<int, std::set<std::uint64_t>> ids;
  for (std::uint32_t f : frames) {
    FrameInput in = frame(f, scene.at(f, rng));
    if (stamps) in.stamp_ns = 1'000'000'000LL + static_cast<std::int64_t>((f - 1) * 1e9 / kCameraHz);
    for (const auto& t : tracker.update(in)) {
      const int object = static_cast<int>(std::lround((t.box.top - 300.0) / 60.0));
      ids[object].insert(t.id);
    }
  }
  return ids;
}

std::vector<std::uint32_t> all_frames(std::uint32_t n) {
  std::vector<std::uint32_t> f;
  for (std::uint32_t i = 1; i <= n; ++i)
    f.push_back(i);
  return f;
}

std::vector<std::uint32_t> drop_randomly(const std::vector<std::uint32_t>& frames, double fraction,
                                         unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution drop(fraction);
  std::vector<std::uint32_t> kept;
  for (std::uint32_t f : frames)
    if (f == 1 || !drop(rng)) kept.push_back(f);
  return kept;
}

std::vector<std::uint32_t> every(const std::vector<std::uint32_t>& frames, std::uint32_t step) {
  std::vector<std::uint32_t> kept;
  for (std::uint32_t f : frames)
    if ((f - 1) % step == 0) kept.push_back(f);
  return kept;
}

}  // namespace

TEST_CASE("Time base seconds: 30 % dropped frames and a 10 Hz replay keep every id", "[track][time]") {
  const auto frames = all_frames(300);
  for (TrackerKind kind :
       {TrackerKind::kByteTrack, TrackerKind::kBotSort, TrackerKind::kOcSort, TrackerKind::kHybridSort}) {
    CAPTURE(to_string(kind));
    TrackerConfig config = make_preset(kind, Preset::kUsvtrack);
    REQUIRE(config.time_base == TimeBase::kSeconds);
    for (const auto& [name, kept] :
         {std::make_pair("full rate", frames), std::make_pair("30 % dropped", drop_randomly(frames, 0.3, 42)),
          std::make_pair("10 Hz", every(frames, 3))}) {
      CAPTURE(name);
      auto tracker = make(config);
      // Stamps only, as a live camera gives them: the frame index is not trusted for time.
      const auto ids = ids_per_object(*tracker, kept, true);
      REQUIRE(ids.size() == 5);
      for (const auto& [object, set] : ids) {
        CAPTURE(object);
        CHECK(set.size() == 1);
      }
    }
  }
}

TEST_CASE("Time base frames counts update() calls: a 10 Hz replay keeps a lost track three times longer",
          "[track][time]") {
  // One object, seen, then hidden for 4 s, then seen again: the usvtrack buffer is 100/30 s.
  for (TimeBase base : {TimeBase::kSeconds, TimeBase::kFrames}) {
    CAPTURE(to_string(base));
    TrackerConfig config = make_preset(TrackerKind::kByteTrack, Preset::kUsvtrack);
    config.time_base = base;
    auto tracker = make(config);
    std::set<std::uint64_t> ids;
    for (std::uint32_t f = 1; f <= 130; ++f) {  // a 10 Hz camera numbering its own frames
      FrameInput in = frame(f, {});
      in.stamp_ns = static_cast<std::int64_t>(f * 1e9 / 10.0);
      const bool hidden = f > 20 && f <= 60;  // 4 s
      if (!hidden) in.detections = {det(300, 300, 60, 30, 0.9)};
      for (const auto& t : tracker->update(in))
        ids.insert(t.id);
    }
    // seconds: lost longer than 3.33 s, so a new id; frames: 40 updates < 100, so the old id comes back.
    CHECK(ids.size() == (base == TimeBase::kSeconds ? 2U : 1U));
  }
}

TEST_CASE("Time base seconds without stamps counts frame indices; lifetimes come from the *_s keys",
          "[track][time]") {
  TrackerConfig config = make_preset(TrackerKind::kOcSort, Preset::kUsvtrack);
  config.ocsort.max_age_s = 0.5;  // 15 frames at 30 Hz
  for (std::uint32_t gap : {14U, 17U}) {
    CAPTURE(gap);
    auto tracker = make(config);
    std::set<std::uint64_t> ids;
    for (std::uint32_t f = 1; f <= 10; ++f)
      for (const auto& t : tracker->update(frame(f, {det(300, 300, 60, 30, 0.9)})))
        ids.insert(t.id);
    // Frames 11 .. 10 + gap are never given to the tracker (dropped); the index says how much time passed.
    for (std::uint32_t f = 11 + gap; f <= 30 + gap; ++f)
      for (const auto& t : tracker->update(frame(f, {det(300, 300, 60, 30, 0.9)})))
        ids.insert(t.id);
    CHECK(ids.size() == (gap < 15 ? 1U : 2U));
  }
}

TEST_CASE("Reference preset keeps time base frames and old files keep their frame-count buffers",
          "[track][time]") {
  CHECK(make_preset(TrackerKind::kByteTrack, Preset::kReference).time_base == TimeBase::kFrames);
  CHECK(make_preset(TrackerKind::kOcSort, Preset::kReference).time_base == TimeBase::kFrames);
  const TrackerConfig usv = make_preset(TrackerKind::kByteTrack, Preset::kUsvtrack);
  CHECK(usv.bytetrack.track_buffer_s == Approx(100.0 / 30.0));
  CHECK(usv.ocsort.max_age_s == Approx(100.0 / 30.0));
}
