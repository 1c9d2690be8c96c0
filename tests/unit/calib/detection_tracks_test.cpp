// Track ids for detections (usvt::calib::track_detections), so that usvt-calib can use a detector's boxes:
// every detection comes back once, with a stable id per moving target, its own box (not the Kalman
// filter's), and -1 when no track took it.

#include <catch2/catch.hpp>

#include <map>
#include <set>
#include <vector>

#include "usvt/calib/detection_tracks.hpp"

namespace usvt::calib {
namespace {

Detection detection(double left, double top, double width, double height, double score) {
  Detection d;
  d.box = {left, top, width, height};
  d.score = score;
  d.class_id = 1;
  return d;
}

TEST_CASE("detections are linked into tracks and keep their own boxes", "[calib]") {
  // Two boats crossing the image in opposite directions at 3 px per frame, with a 1 px jitter on the first;
  // one low-scored false alarm in frame 10 away from both.
  std::vector<std::vector<Detection>> frames(40);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double t = static_cast<double>(k);
    frames[k].push_back(detection(200.0 + 3.0 * t + (k % 2 == 0 ? 1.0 : -1.0), 500.0, 120.0, 40.0, 0.9));
    frames[k].push_back(detection(1500.0 - 3.0 * t, 520.0, 90.0, 35.0, 0.8));
  }
  frames[9].push_back(detection(900.0, 200.0, 20.0, 10.0, 0.2));

  auto tracked = track_detections(frames, {});
  REQUIRE(tracked);
  REQUIRE(tracked->size() == 81);  // every detection once
  std::map<double, std::set<int>> ids_by_top;
  std::size_t untracked = 0;
  for (const TrackedBox& t : *tracked) {
    REQUIRE(t.frame >= 1);
    REQUIRE(t.frame <= frames.size());
    // The box is one of its frame's detections exactly.
    bool found = false;
    for (const Detection& d : frames[t.frame - 1]) {
      found = found || (d.box.left == t.box.left && d.box.top == t.box.top && d.box.width == t.box.width &&
                        d.box.height == t.box.height && d.score == t.score);
    }
    CHECK(found);
    CHECK(t.class_id == 1);
    if (t.id < 0) {
      ++untracked;
      CHECK(t.box.top == 200.0);  // the false alarm
    } else {
      ids_by_top[t.box.top].insert(t.id);
    }
  }
  CHECK(untracked == 1);
  REQUIRE(ids_by_top.size() == 2);
  CHECK(ids_by_top[500.0].size() == 1);  // one id for the whole crossing, jitter and all
  CHECK(ids_by_top[520.0].size() == 1);
  CHECK(*ids_by_top[500.0].begin() != *ids_by_top[520.0].begin());
}

TEST_CASE("detection tracking refuses a bad configuration", "[calib]") {
  DetectionTrackingConfig config;
  config.min_iou = 0.0;
  auto r = track_detections({}, config);
  REQUIRE_FALSE(r);
  CHECK(r.status().code() == StatusCode::kInvalidArgument);
  config = {};
  config.frame_rate_hz = -1.0;
  CHECK_FALSE(track_detections({}, config));
  // No frames: no boxes.
  auto empty = track_detections({}, {});
  REQUIRE(empty);
  CHECK(empty->empty());
}

}  // namespace
}  // namespace usvt::calib
