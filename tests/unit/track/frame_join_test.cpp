// The tracker process's input join (usvt/track/frame_join.hpp) without DDS: detections, clusters and ego
// pose of a frame released together, the waits and their timeouts, frames out of order and going backwards,
// and the end of a sequence.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "usvt/track/frame_join.hpp"

using namespace usvt::track;

namespace {

constexpr std::int64_t kMs = 1'000'000;

usvt::FrameDetections dets(std::uint32_t frame, std::int64_t stamp_ns = 0, const std::string& seq = "river") {
  usvt::FrameDetections d;
  d.sequence = seq;
  d.frame = frame;
  d.stamp_ns = stamp_ns;
  d.detections.push_back({{10.0, 20.0, 30.0, 40.0}, 0, 0.9});
  return d;
}

usvt::FrameClusters clusters(std::uint32_t frame, bool radar_less = false) {
  usvt::FrameClusters c;
  c.sequence = "river";
  c.frame = frame;
  c.radar_less = radar_less;
  c.clusters.resize(radar_less ? 0 : 2);
  return c;
}

usvt::EgoPose pose(double east) {
  usvt::EgoPose p;
  p.east_m = east;
  p.position_valid = p.attitude_valid = true;
  return p;
}

FrameJoinOptions live(bool radar = true, bool need_pose = false) {
  FrameJoinOptions o;
  o.radar = radar;
  o.need_pose = need_pose;
  o.lockstep = false;
  o.join_timeout_ns = 500 * kMs;
  o.eos_grace_ns = 2000 * kMs;
  return o;
}

FrameJoinOptions lockstep(bool radar = true, bool need_pose = false) {
  FrameJoinOptions o = live(radar, need_pose);
  o.lockstep = true;
  return o;
}

bool accept_all(const usvt::FrameDetections&) {
  return true;
}

// Every step the join gives now, in order.
std::vector<JoinStep> drain(FrameJoin& join, std::int64_t now_ns) {
  std::vector<JoinStep> steps;
  while (auto step = join.next(now_ns, accept_all))
    steps.push_back(std::move(*step));
  return steps;
}

}  // namespace

TEST_CASE("frame join: a frame is released once its detections, clusters and pose are all there", "[track]") {
  FrameJoin join(lockstep(true, true), 0);
  join.add_detections(dets(1), 11, 0);
  CHECK(drain(join, 0).empty());  // no clusters, no pose
  join.add_clusters(clusters(1), 12);
  CHECK(drain(join, 0).empty());  // no pose yet
  join.add_pose(1, pose(5.0));
  const auto steps = drain(join, 0);
  REQUIRE(steps.size() == 1);
  const JoinStep& s = steps[0];
  CHECK(s.kind == JoinStep::Kind::kTrack);
  CHECK_FALSE(s.camera_only);
  CHECK(s.frame.detections.frame == 1);
  CHECK(s.frame.detections.detections.size() == 1);
  CHECK(s.frame.source_stamp_ns == 11);
  REQUIRE(s.frame.clusters);
  CHECK(s.frame.clusters->clusters.size() == 2);
  CHECK(s.frame.radar_source_ns == 12);
  REQUIRE(s.frame.pose);
  CHECK(s.frame.pose->east_m == 5.0);
  CHECK(join.counters().frames_released == 1);
  CHECK(join.waiting_detections() == 0);
  CHECK(join.waiting_clusters() == 0);
  CHECK(join.waiting_poses() == 0);
}

TEST_CASE("frame join: live mode waits for the clusters up to the timeout, then tracks camera-only",
          "[track]") {
  FrameJoin join(live(), 0);
  join.add_detections(dets(1), 0, 100 * kMs);
  CHECK(drain(join, 100 * kMs).empty());
  CHECK(drain(join, 600 * kMs).empty());  // exactly the timeout: still waiting
  SECTION("the clusters come in time") {
    join.add_clusters(clusters(1), 0);
    const auto steps = drain(join, 600 * kMs);
    REQUIRE(steps.size() == 1);
    CHECK(steps[0].frame.clusters);
    CHECK_FALSE(steps[0].camera_only);
  }
  SECTION("they do not: camera-only after the timeout, and late clusters are dropped later") {
    const auto steps = drain(join, 600 * kMs + 1);
    REQUIRE(steps.size() == 1);
    CHECK(steps[0].kind == JoinStep::Kind::kTrack);
    CHECK(steps[0].camera_only);
    CHECK_FALSE(steps[0].frame.clusters);
    CHECK(join.counters().camera_only_frames == 1);
    join.add_clusters(clusters(1), 0);
    join.add_detections(dets(2), 0, 700 * kMs);
    join.add_clusters(clusters(2), 0);
    const auto next = drain(join, 700 * kMs);
    REQUIRE(next.size() == 2);
    CHECK(next[0].kind == JoinStep::Kind::kClustersWithoutDetections);
    CHECK(next[1].kind == JoinStep::Kind::kTrack);
    CHECK(next[1].frame.detections.frame == 2);
    CHECK(next[1].frame.clusters);
    CHECK(join.counters().clusters_without_detections == 1);
  }
}

TEST_CASE("frame join: lockstep mode waits for the clusters as long as it takes", "[track]") {
  FrameJoin join(lockstep(), 0);
  join.add_detections(dets(1), 0, 0);
  CHECK(drain(join, 3600'000 * kMs).empty());
  join.add_clusters(clusters(1, true), 0);
  const auto steps = drain(join, 3600'000 * kMs);
  REQUIRE(steps.size() == 1);
  REQUIRE(steps[0].frame.clusters);
  CHECK(steps[0].frame.clusters->radar_less);  // a radar-less frame is still joined, not camera-only
  CHECK_FALSE(steps[0].camera_only);
}

TEST_CASE("frame join: a later frame's clusters mean this frame's will not come", "[track]") {
  FrameJoin join(lockstep(), 0);
  join.add_detections(dets(1), 0, 0);
  join.add_detections(dets(2), 0, 0);
  join.add_clusters(clusters(2), 0);
  const auto steps = drain(join, 0);
  REQUIRE(steps.size() == 2);
  CHECK(steps[0].frame.detections.frame == 1);
  CHECK(steps[0].camera_only);
  CHECK(steps[1].frame.detections.frame == 2);
  CHECK_FALSE(steps[1].camera_only);
  CHECK(join.counters().camera_only_frames == 1);
}

TEST_CASE("frame join: clusters whose detections never came are dropped, counted", "[track]") {
  FrameJoin join(lockstep(), 0);
  join.add_clusters(clusters(1), 0);
  join.add_clusters(clusters(2), 0);
  CHECK(drain(join, 0).empty());  // no detections: nothing to decide
  join.add_detections(dets(3), 0, 0);
  join.add_clusters(clusters(3), 0);
  const auto steps = drain(join, 0);
  REQUIRE(steps.size() == 3);
  CHECK(steps[0].kind == JoinStep::Kind::kClustersWithoutDetections);
  CHECK(steps[1].kind == JoinStep::Kind::kClustersWithoutDetections);
  CHECK(steps[2].kind == JoinStep::Kind::kTrack);
  CHECK(steps[2].frame.clusters);
  CHECK(join.counters().clusters_without_detections == 2);
}

TEST_CASE("frame join: the pose is waited for until a later frame's pose or the timeout", "[track]") {
  SECTION("a later frame's pose: released without its own") {
    FrameJoin join(lockstep(false, true), 0);
    join.add_detections(dets(1), 0, 0);
    CHECK(drain(join, 0).empty());
    join.add_pose(2, pose(2.0));
    const auto steps = drain(join, 0);
    REQUIRE(steps.size() == 1);
    CHECK_FALSE(steps[0].frame.pose);
    CHECK(join.waiting_poses() == 1);  // frame 2's is kept for frame 2
    join.add_detections(dets(2), 0, 0);
    const auto next = drain(join, 0);
    REQUIRE(next.size() == 1);
    REQUIRE(next[0].frame.pose);
    CHECK(next[0].frame.pose->east_m == 2.0);
  }
  SECTION("live mode: released without it after the timeout; lockstep: never") {
    FrameJoin live_join(live(false, true), 0);
    FrameJoin lockstep_join(lockstep(false, true), 0);
    for (FrameJoin* join : {&live_join, &lockstep_join}) {
      join->add_detections(dets(1), 0, 0);
      CHECK(drain(*join, 500 * kMs).empty());
    }
    const auto steps = drain(live_join, 500 * kMs + 1);
    REQUIRE(steps.size() == 1);
    CHECK_FALSE(steps[0].frame.pose);
    CHECK_FALSE(steps[0].camera_only);  // radar off: no camera-only count
    CHECK(drain(lockstep_join, 3600'000 * kMs).empty());
  }
  SECTION("older poses go with the frame released; the kept ones are bounded") {
    FrameJoin join(lockstep(false, true), 0);
    for (std::uint32_t f = 1; f <= FrameJoin::kMaxPoses + 10; ++f)
      join.add_pose(f, pose(static_cast<double>(f)));
    CHECK(join.waiting_poses() == FrameJoin::kMaxPoses);  // the oldest dropped
    join.add_detections(dets(20), 0, 0);
    const auto steps = drain(join, 0);
    REQUIRE(steps.size() == 1);
    REQUIRE(steps[0].frame.pose);
    CHECK(steps[0].frame.pose->east_m == 20.0);
    CHECK(join.waiting_poses() == FrameJoin::kMaxPoses + 10 - 20);
  }
  SECTION("without need_pose a pose is ignored and nothing waits for one") {
    FrameJoin join(lockstep(false, false), 0);
    join.add_pose(1, pose(1.0));
    join.add_detections(dets(1), 0, 0);
    const auto steps = drain(join, 0);
    REQUIRE(steps.size() == 1);
    CHECK_FALSE(steps[0].frame.pose);
  }
}

TEST_CASE("frame join: with radar off clusters are ignored and frames go at once", "[track]") {
  FrameJoin join(live(false), 0);
  join.add_clusters(clusters(1), 0);
  join.add_detections(dets(1), 0, 0);
  const auto steps = drain(join, 0);
  REQUIRE(steps.size() == 1);
  CHECK_FALSE(steps[0].frame.clusters);
  CHECK_FALSE(steps[0].camera_only);
  CHECK(join.waiting_clusters() == 0);
  CHECK(join.counters().camera_only_frames == 0);
}

TEST_CASE("frame join: frames arriving out of order are released in frame order; a repeat replaces",
          "[track]") {
  FrameJoin join(lockstep(), 0);
  join.add_detections(dets(3), 0, 0);
  join.add_detections(dets(2), 0, 0);
  CHECK(drain(join, 0).empty());  // frame 2 waits for its clusters, frame 3 behind it
  auto again = dets(2);
  again.detections.clear();
  join.add_detections(again, 7, 0);  // the same frame again: the newer sample wins
  join.add_clusters(clusters(2), 0);
  auto steps = drain(join, 0);
  REQUIRE(steps.size() == 1);
  CHECK(steps[0].frame.detections.frame == 2);
  CHECK(steps[0].frame.detections.detections.empty());
  CHECK(steps[0].frame.source_stamp_ns == 7);
  CHECK(steps[0].frame.clusters);
  join.add_clusters(clusters(3), 0);
  steps = drain(join, 0);
  REQUIRE(steps.size() == 1);
  CHECK(steps[0].frame.detections.frame == 3);
  CHECK(steps[0].frame.clusters);
}

TEST_CASE("frame join: detections the order guard refuses are dropped with their clusters", "[track]") {
  FrameJoin join(lockstep(), 0);
  std::uint32_t newest = 5;  // a guard as the process's: frames not after the newest tracked are refused
  const auto accepts = [&](const usvt::FrameDetections& d) { return d.frame > newest; };
  join.add_detections(dets(4), 0, 0);
  join.add_clusters(clusters(4), 0);
  join.add_detections(dets(6), 0, 0);
  join.add_clusters(clusters(6), 0);
  auto step = join.next(0, accepts);
  REQUIRE(step);
  CHECK(step->kind == JoinStep::Kind::kRefused);
  CHECK(step->frame.detections.frame == 4);
  CHECK(step->frame.detections.sequence == "river");
  CHECK(join.waiting_clusters() == 1);  // frame 4's went with it
  step = join.next(0, accepts);
  REQUIRE(step);
  CHECK(step->kind == JoinStep::Kind::kTrack);
  CHECK(step->frame.detections.frame == 6);
  newest = 6;
  join.add_detections(dets(6), 0, 0);  // a duplicate after it was tracked
  step = join.next(0, accepts);
  REQUIRE(step);
  CHECK(step->kind == JoinStep::Kind::kRefused);
  CHECK_FALSE(join.next(0, accepts));
  CHECK(join.counters().frames_refused == 2);
  CHECK(join.counters().frames_released == 1);
}

TEST_CASE("frame join: the end of a sequence", "[track]") {
  const TrackProgress fresh{false, "river", 0};
  SECTION("complete once nothing waits and every announced frame was tracked") {
    FrameJoin join(lockstep(), 0);
    CHECK_FALSE(join.take_completed(0, fresh));  // no marker
    join.add_detections(dets(1), 0, 0);
    join.add_clusters(clusters(1), 0);
    join.add_detections(dets(2), 0, 0);
    join.end_of_sequence({"river", 2, 2});
    CHECK(drain(join, 0).size() == 1);
    CHECK_FALSE(join.take_completed(0, fresh));  // frame 2 still waits for its clusters
    join.add_clusters(clusters(2), 0);
    CHECK(drain(join, 0).size() == 1);
    const auto end = join.take_completed(0, fresh);
    REQUIRE(end);
    CHECK(end->sequence == "river");
    CHECK(end->camera_frames == 2);
    CHECK_FALSE(join.end_pending());
    CHECK_FALSE(join.take_completed(0, fresh));  // reported once
  }
  SECTION("frames lost upstream: live mode gives up after the input has been quiet, lockstep far later") {
    FrameJoin live_join(live(), 0);
    FrameJoin lockstep_join(lockstep(), 0);
    for (FrameJoin* join : {&live_join, &lockstep_join}) {
      join->input_arrived(1000 * kMs);
      join->end_of_sequence({"river", 3, 3});
      CHECK_FALSE(join->take_completed(3000 * kMs, fresh));  // exactly the grace
    }
    const auto end = live_join.take_completed(3000 * kMs + 1, fresh);
    REQUIRE(end);
    CHECK(end->camera_frames == 3);
    // Lockstep: a slow stage may still be working; 30 s of quiet input means the frames were lost (the
    // caller reports it as an error and exits non-zero) instead of a tracker waiting for ever.
    CHECK_FALSE(lockstep_join.take_completed(31'000 * kMs, fresh));
    CHECK(lockstep_join.take_completed(31'000 * kMs + 1, fresh));
  }
  SECTION("a resumed tracker is done with the announced last frame of the same sequence") {
    FrameJoin join(lockstep(), 0);
    join.end_of_sequence({"river", 40, 40});
    CHECK_FALSE(join.take_completed(0, {true, "river", 39}));
    CHECK_FALSE(join.take_completed(0, {true, "lake", 40}));
    CHECK_FALSE(join.take_completed(0, {false, "river", 40}));  // not resumed: it counts its own frames
    CHECK(join.take_completed(0, {true, "river", 40}));
  }
  SECTION("a later marker replaces an earlier one") {
    FrameJoin join(lockstep(), 0);
    join.end_of_sequence({"river", 5, 5});
    join.end_of_sequence({"lake", 0, 0});
    const auto end = join.take_completed(0, fresh);
    REQUIRE(end);
    CHECK(end->sequence == "lake");
  }
}
