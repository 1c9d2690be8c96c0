// ROS 2's QoS profiles as usvt's ROS 2 endpoints use them (usvt/ros2/dds.hpp): sensor data best effort, the
// default profile reliable, both volatile keep-last; writers XCDR1 only, readers XCDR1 and XCDR2.
#include <catch2/catch.hpp>

#include <string>

#include "usvt/ros2/dds.hpp"

namespace {

struct Qos {
  dds_reliability_kind_t reliability = DDS_RELIABILITY_RELIABLE;
  dds_durability_kind_t durability = DDS_DURABILITY_TRANSIENT_LOCAL;
  dds_history_kind_t history = DDS_HISTORY_KEEP_ALL;
  int32_t depth = 0;
  uint32_t representations = 0;
  dds_data_representation_id_t first = -1;
};

Qos read(const usvt::dds::QosPtr& qos) {
  Qos q;
  dds_duration_t blocking = 0;
  REQUIRE(dds_qget_reliability(qos.get(), &q.reliability, &blocking));
  REQUIRE(dds_qget_durability(qos.get(), &q.durability));
  REQUIRE(dds_qget_history(qos.get(), &q.history, &q.depth));
  dds_data_representation_id_t* values = nullptr;
  REQUIRE(dds_qget_data_representation(qos.get(), &q.representations, &values));
  if (q.representations > 0) q.first = values[0];
  dds_free(values);
  return q;
}

}  // namespace

TEST_CASE("the ROS 2 sensor-data profile is best effort, volatile, keep last 5", "[ingest][ros2][qos]") {
  const Qos q = read(usvt::ros2::make_qos(false, usvt::ros2::kSensorDataDepth, false));
  CHECK(q.reliability == DDS_RELIABILITY_BEST_EFFORT);
  CHECK(q.durability == DDS_DURABILITY_VOLATILE);
  CHECK(q.history == DDS_HISTORY_KEEP_LAST);
  CHECK(q.depth == 5);
  CHECK(q.representations == 2);
  CHECK(q.first == DDS_DATA_REPRESENTATION_XCDR1);
}

TEST_CASE("the ROS 2 default profile is reliable, volatile, keep last 10 and writers write XCDR1 only",
          "[ingest][ros2][qos]") {
  const Qos q = read(usvt::ros2::make_qos(true, usvt::ros2::kDefaultDepth, true));
  CHECK(q.reliability == DDS_RELIABILITY_RELIABLE);
  CHECK(q.durability == DDS_DURABILITY_VOLATILE);
  CHECK(q.depth == 10);
  CHECK(q.representations == 1);
  CHECK(q.first == DDS_DATA_REPRESENTATION_XCDR1);
}

TEST_CASE("ROS 2 types carry ROS 2's DDS type names", "[ingest][ros2][qos]") {
  using usvt::dds::TypeSupport;
  CHECK(std::string(TypeSupport<sensor_msgs_msg_dds__PointCloud2_>::descriptor()->m_typename) ==
        "sensor_msgs::msg::dds_::PointCloud2_");
  CHECK(std::string(TypeSupport<sensor_msgs_msg_dds__CompressedImage_>::descriptor()->m_typename) ==
        "sensor_msgs::msg::dds_::CompressedImage_");
  CHECK(std::string(TypeSupport<vision_msgs_msg_dds__Detection2DArray_>::descriptor()->m_typename) ==
        "vision_msgs::msg::dds_::Detection2DArray_");
  CHECK(std::string(TypeSupport<usvt_msgs_msg_dds__TrackArray_>::descriptor()->m_typename) ==
        "usvt_msgs::msg::dds_::TrackArray_");
}
