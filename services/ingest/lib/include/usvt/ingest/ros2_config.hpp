#pragma once
// Configuration of usvt-ingest's ROS 2 sources (ingest.live.ros2.*, docs/ros2.md): which ROS 2 topics feed
// the camera, radar, GPS and IMU streams, with which QoS, and how PointCloud2 fields map onto radar points.

#include <string>

#include "usvt/common/config.hpp"
#include "usvt/ingest/ros2_decode.hpp"
#include "usvt/ingest/sensor_clock.hpp"

namespace usvt::ingest {

// rclcpp's sensor-data profile (best effort, volatile, keep last `depth`, default 5) or its default profile
// (reliable, volatile, keep last `depth`, default 10). The reader takes XCDR1 (what ROS 2 writes) and XCDR2.
enum class Ros2Qos { kSensorData, kReliable };
const char* to_string(Ros2Qos qos);

struct Ros2TopicConfig {
  bool enabled = false;
  std::string topic;      // ROS 2 name as configured ("/radar/points")
  std::string dds_topic;  // its DDS topic ("rt/radar/points")
  Ros2Qos qos = Ros2Qos::kSensorData;
  int depth = 5;            // history depth
  SensorClockConfig clock;  // header stamp (use_sensor_time) or receive time - latency
};

struct Ros2RadarConfig {
  Ros2TopicConfig topic;
  ros2::RadarFieldMap fields;
};

enum class Ros2ImageType { kImage, kCompressed };  // sensor_msgs/Image, sensor_msgs/CompressedImage

struct Ros2CameraConfig {
  Ros2TopicConfig topic;
  Ros2ImageType type = Ros2ImageType::kImage;
  ros2::ImageOutput output;  // what usvt/camera/image carries
};

struct Ros2LiveConfig {
  Ros2CameraConfig camera;
  Ros2RadarConfig radar;
  Ros2TopicConfig gps;  // sensor_msgs/NavSatFix
  Ros2TopicConfig imu;  // sensor_msgs/Imu
  [[nodiscard]] bool any_enabled() const {
    return camera.topic.enabled || radar.topic.enabled || gps.enabled || imu.enabled;
  }
};

// Reads ingest.live.ros2 into `out`; every problem is recorded in `reader` (unknown keys by reader.finish()).
void load_ros2_config(config::ConfigReader& reader, Ros2LiveConfig& out);

}  // namespace usvt::ingest
