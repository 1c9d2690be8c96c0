// usvt-ros2-bridge's conversions (services/tools/ros2_bridge/src/convert.hpp), without a bus: track lists to
// vision_msgs/Detection2DArray and usvt_msgs/TrackArray, cluster lists to usvt_msgs/ClusterArray.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>

#include "convert.hpp"
#include "ros2msg_schema.hpp"

namespace {

namespace b = usvt::ros2_bridge;

usvt_msg_TrackList track_list(usvt_msg_Track* tracks, std::uint32_t n) {
  usvt_msg_TrackList list;
  std::memset(&list, 0, sizeof(list));
  std::strcpy(list.header.sequence_name, "river-01");
  list.header.frame = 9;
  list.header.stamp_ns = -1'500'000'000LL;  // before the epoch: sec -2, nanosec 5e8
  std::strcpy(list.tracker, "ocsort");
  list.tracks._length = list.tracks._maximum = n;
  list.tracks._buffer = tracks;
  return list;
}

}  // namespace

TEST_CASE("a track becomes a Detection2D with its id, class, score and centred box", "[ros2][bridge]") {
  usvt_msg_Track t;
  std::memset(&t, 0, sizeof(t));
  t.id = 18446744073709551615ULL;
  t.class_id = 2;
  t.box = {10.0, 20.0, 30.0, 40.0};
  t.score = 0.25;
  const usvt_msg_TrackList list = track_list(&t, 1);
  usvt::dds::Owned<vision_msgs_msg_dds__Detection2DArray_> out;
  b::to_detections(list, {"cam0", "radar0"}, out.get());
  CHECK(out->header.stamp.sec == -2);
  CHECK(out->header.stamp.nanosec == 500000000U);
  CHECK(std::string(out->header.frame_id) == "cam0");
  REQUIRE(out->detections._length == 1);
  const auto& d = out->detections._buffer[0];
  CHECK(std::string(d.id) == "18446744073709551615");
  CHECK(std::string(d.header.frame_id) == "cam0");
  REQUIRE(d.results._length == 1);
  CHECK(std::string(d.results._buffer[0].hypothesis.class_id) == "vessel");
  CHECK(d.results._buffer[0].hypothesis.score == 0.25);
  CHECK(d.bbox.center.position.x == 25.0);
  CHECK(d.bbox.center.position.y == 40.0);
  CHECK(d.bbox.size_x == 30.0);
  CHECK(d.bbox.size_y == 40.0);
}

TEST_CASE("an empty track list gives empty arrays", "[ros2][bridge]") {
  const usvt_msg_TrackList list = track_list(nullptr, 0);
  usvt::dds::Owned<vision_msgs_msg_dds__Detection2DArray_> detections;
  b::to_detections(list, {}, detections.get());
  CHECK(detections->detections._length == 0);
  usvt::dds::Owned<usvt_msgs_msg_dds__TrackArray_> tracks;
  b::to_track_array(list, {}, tracks.get());
  CHECK(tracks->tracks._length == 0);
  CHECK(std::string(tracks->sequence_name) == "river-01");
  CHECK(std::string(tracks->tracker) == "ocsort");
  CHECK(tracks->frame == 9);
}

TEST_CASE("cluster flags become validity members", "[ros2][bridge]") {
  usvt_msg_RadarCluster c;
  std::memset(&c, 0, sizeof(c));
  c.flags = usvt_msg_CLUSTER_IMAGE_BOX_VALID;
  c.image_box = {1.0, 2.0, 3.0, 4.0};
  c.class_hint = 1;
  usvt_msg_RadarClusters in;
  std::memset(&in, 0, sizeof(in));
  in.radar_less = false;
  in.clusters._length = in.clusters._maximum = 1;
  in.clusters._buffer = &c;
  usvt::dds::Owned<usvt_msgs_msg_dds__ClusterArray_> out;
  b::to_cluster_array(in, {"camera", "radar_front"}, out.get());
  CHECK(std::string(out->header.frame_id) == "radar_front");
  REQUIRE(out->clusters._length == 1);
  CHECK_FALSE(out->clusters._buffer[0].velocity_valid);
  CHECK(out->clusters._buffer[0].image_box_valid);
  CHECK(out->clusters._buffer[0].image_height_px == 4.0);
  CHECK(out->clusters._buffer[0].class_hint == 1);
}

TEST_CASE("class names follow the ObjectClass values", "[ros2][bridge]") {
  CHECK(b::class_name(0) == "ship");
  CHECK(b::class_name(1) == "boat");
  CHECK(b::class_name(2) == "vessel");
  CHECK(b::class_name(3) == "unknown");
  CHECK(b::class_name(-1) == "class_-1");
}

TEST_CASE("an MCAP ros2msg schema holds the type's definition and each type it uses once", "[ros2][bridge]") {
  auto schema = usvt::ros2_bridge::ros2msg_schema("vision_msgs/msg/Detection2DArray");
  REQUIRE(schema);
  CHECK(schema->rfind("std_msgs/Header header\n", 0) == 0);
  for (const char* used : {"std_msgs/Header", "builtin_interfaces/Time", "vision_msgs/Detection2D",
                           "vision_msgs/ObjectHypothesisWithPose", "vision_msgs/ObjectHypothesis",
                           "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose", "geometry_msgs/Point",
                           "geometry_msgs/Quaternion", "vision_msgs/BoundingBox2D", "vision_msgs/Pose2D",
                           "vision_msgs/Point2D"}) {
    const std::string section = "\nMSG: " + std::string(used) + "\n";
    const auto at = schema->find(section);
    CHECK(at != std::string::npos);
    CHECK(schema->find(section, at + 1) == std::string::npos);
  }
  auto tracks = usvt::ros2_bridge::ros2msg_schema("usvt_msgs/msg/TrackArray");
  REQUIRE(tracks);
  CHECK(tracks->find("\nMSG: usvt_msgs/Track\n") != std::string::npos);
  auto unknown = usvt::ros2_bridge::ros2msg_schema("nav_msgs/msg/Odometry");
  REQUIRE_FALSE(unknown);
  CHECK(unknown.status().code() == usvt::StatusCode::kNotFound);
}
