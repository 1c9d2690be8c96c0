// ingest.live.ros2.* (usvt/ingest/ros2_config.hpp through the ingest loader): defaults, DDS topic names, QoS,
// field mapping, and the problems reported with their key.
#include <catch2/catch.hpp>

#include <string>

#include "usvt/ingest/config.hpp"

namespace {

usvt::Expected<usvt::ingest::IngestConfig> load(const std::string& ros2_yaml, const std::string& extra = "") {
  const std::string text = "ingest:\n  mode: live\n  live:\n" + extra + "    ros2:\n" + ros2_yaml;
  auto reader = usvt::config::ConfigReader::from_string(text, "ros2.yaml");
  if (!reader) return reader.status();
  usvt::ingest::IngestConfig c = usvt::ingest::load_ingest_config(*reader);
  if (auto s = reader->finish(); !s.is_ok()) return s;
  return c;
}

}  // namespace

TEST_CASE("a ROS 2 radar topic with mapped fields loads with ROS 2's defaults", "[ingest][ros2][config]") {
  auto c = load(
      "      radar:\n"
      "        enabled: true\n"
      "        topic: /radar/points\n"
      "        fields: {doppler_mps: velocity, power_db: rcs}\n"
      "      imu:\n"
      "        enabled: true\n"
      "        topic: imu/data\n"
      "        qos: reliable\n");
  REQUIRE(c);
  const auto& ros2 = c->live.ros2;
  CHECK(ros2.any_enabled());
  CHECK(ros2.radar.topic.dds_topic == "rt/radar/points");
  CHECK(ros2.radar.topic.qos == usvt::ingest::Ros2Qos::kSensorData);
  CHECK(ros2.radar.topic.depth == 5);
  CHECK(ros2.radar.fields.x_m == "x");
  CHECK(ros2.radar.fields.doppler_mps == "velocity");
  CHECK(ros2.radar.fields.power_db == "rcs");
  CHECK(ros2.radar.fields.range_m.empty());
  CHECK(ros2.imu.dds_topic == "rt/imu/data");
  CHECK(ros2.imu.qos == usvt::ingest::Ros2Qos::kReliable);
  CHECK(ros2.imu.depth == 10);
  CHECK_FALSE(ros2.camera.topic.enabled);
  CHECK_FALSE(ros2.gps.enabled);
}

TEST_CASE("a ROS 2 compressed camera topic loads with its output encoding", "[ingest][ros2][config]") {
  auto c = load(
      "      camera:\n"
      "        enabled: true\n"
      "        topic: /camera/image_raw/compressed\n"
      "        type: compressed\n"
      "        encoding: bgr8\n"
      "        latency_ms: 20\n");
  REQUIRE(c);
  const auto& cam = c->live.ros2.camera;
  CHECK(cam.type == usvt::ingest::Ros2ImageType::kCompressed);
  CHECK(cam.output.encoding == usvt::ImageEncoding::kBgr8);
  CHECK(cam.topic.clock.latency_ns == 20'000'000);
}

TEST_CASE("bad ROS 2 settings are reported with their key", "[ingest][ros2][config]") {
  const auto refused = [](const std::string& yaml, const std::string& needle, const std::string& extra = "") {
    auto c = load(yaml, extra);
    REQUIRE_FALSE(c);
    CHECK_THAT(c.status().message(), Catch::Contains(needle));
  };
  SECTION("an unknown key") {
    refused("      radar:\n        enabled: true\n        topic: /r\n        feilds: {}\n",
            "ingest.live.ros2.radar.feilds");
  }
  SECTION("an unknown field member") {
    refused("      radar:\n        enabled: true\n        topic: /r\n        fields: {speed: v}\n",
            "ingest.live.ros2.radar.fields.speed");
  }
  SECTION("a missing topic") {
    refused("      gps:\n        enabled: true\n", "ingest.live.ros2.gps.topic");
  }
  SECTION("a bad QoS name") {
    refused("      gps:\n        enabled: true\n        topic: /fix\n        qos: best\n",
            "ingest.live.ros2.gps.qos");
  }
  SECTION("a bad image type") {
    refused("      camera:\n        enabled: true\n        topic: /c\n        type: raw\n",
            "ingest.live.ros2.camera.type");
  }
  SECTION("an empty topic name") {
    refused("      imu:\n        enabled: true\n        topic: /\n", "ingest.live.ros2.imu.topic");
  }
  SECTION("x unmapped") {
    refused("      radar:\n        enabled: true\n        topic: /r\n        fields: {x_m: ''}\n",
            "ingest.live.ros2.radar.fields");
  }
  SECTION("a sensor with two sources") {
    refused("      radar:\n        enabled: true\n        topic: /r\n", "a sensor has one source",
            "    radar:\n      enabled: true\n      port: 5601\n");
  }
}
