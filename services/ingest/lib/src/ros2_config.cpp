#include "usvt/ingest/ros2_config.hpp"

#include <cmath>

namespace usvt::ingest {
namespace {

constexpr int kSensorDataDepth = 5;  // rclcpp's sensor-data profile
constexpr int kReliableDepth = 10;   // rclcpp's default profile

void load_topic(config::Section& in, Ros2TopicConfig& t) {
  t.enabled = in.optional<bool>("enabled", false);
  t.topic = t.enabled ? in.required<std::string>("topic") : in.optional<std::string>("topic", "");
  if (t.enabled && !t.topic.empty()) {
    auto dds = ros2::dds_topic_name(t.topic);
    if (dds) {
      t.dds_topic = *dds;
    } else {
      in.reject("topic", dds.status().message());
    }
  }
  const std::string qos = in.optional<std::string>("qos", "sensor_data");
  if (qos == "sensor_data") {
    t.qos = Ros2Qos::kSensorData;
  } else if (qos == "reliable") {
    t.qos = Ros2Qos::kReliable;
  } else {
    in.reject("qos", "must be 'sensor_data' or 'reliable', not '" + qos + "'");
  }
  t.depth = in.optional<int>("depth", t.qos == Ros2Qos::kReliable ? kReliableDepth : kSensorDataDepth);
  in.require(t.depth >= 1, "depth", "must be >= 1");
  t.clock.use_sensor_time = in.optional<bool>("use_sensor_time", true);
  const double latency_ms = in.optional<double>("latency_ms", 0.0);
  in.require(latency_ms >= 0.0, "latency_ms", "must be >= 0");
  t.clock.latency_ns = static_cast<std::int64_t>(std::llround(latency_ms * 1e6));
  const int window = in.optional<int>("offset_window", 101);
  in.require(window >= 1, "offset_window", "must be >= 1");
  t.clock.offset_window = static_cast<std::size_t>(window < 1 ? 1 : window);
}

void load_fields(config::Section& in, ros2::RadarFieldMap& f) {
  f.x_m = in.optional<std::string>("fields.x_m", "x");
  f.y_m = in.optional<std::string>("fields.y_m", "y");
  f.z_m = in.optional<std::string>("fields.z_m", "z");
  in.require(!f.x_m.empty() && !f.y_m.empty() && !f.z_m.empty(), "fields",
             "x_m, y_m and z_m need a field name");
  f.doppler_mps = in.optional<std::string>("fields.doppler_mps", "");
  f.power_db = in.optional<std::string>("fields.power_db", "");
  f.range_m = in.optional<std::string>("fields.range_m", "");
  f.azimuth_deg = in.optional<std::string>("fields.azimuth_deg", "");
  f.elevation_deg = in.optional<std::string>("fields.elevation_deg", "");
  f.comp_velocity_mps = in.optional<std::string>("fields.comp_velocity_mps", "");
  f.comp_height_m = in.optional<std::string>("fields.comp_height_m", "");
  const std::string unit = in.optional<std::string>("angle_unit", "deg");
  if (unit == "deg") {
    f.angle_unit = ros2::AngleUnit::kDegrees;
  } else if (unit == "rad") {
    f.angle_unit = ros2::AngleUnit::kRadians;
  } else {
    in.reject("angle_unit", "must be 'deg' or 'rad', not '" + unit + "'");
  }
  f.derive_polar = in.optional<bool>("derive_polar", true);
}

void load_camera(config::Section& in, Ros2CameraConfig& c) {
  load_topic(in, c.topic);
  const std::string type = in.optional<std::string>("type", "image");
  if (type == "image") {
    c.type = Ros2ImageType::kImage;
  } else if (type == "compressed") {
    c.type = Ros2ImageType::kCompressed;
  } else {
    in.reject("type", "must be 'image' (sensor_msgs/Image) or 'compressed' (sensor_msgs/CompressedImage)");
  }
  const std::string encoding = in.optional<std::string>("encoding", "jpeg");
  if (encoding == "jpeg") {
    c.output.encoding = ImageEncoding::kJpeg;
  } else if (encoding == "bgr8") {
    c.output.encoding = ImageEncoding::kBgr8;
  } else {
    in.reject("encoding", "must be 'jpeg' or 'bgr8', not '" + encoding + "'");
  }
  c.output.jpeg_quality = in.optional<int>("jpeg_quality", 90);
  in.require(c.output.jpeg_quality >= 1 && c.output.jpeg_quality <= 100, "jpeg_quality", "must be in 1..100");
}

}  // namespace

const char* to_string(Ros2Qos qos) {
  return qos == Ros2Qos::kReliable ? "reliable" : "sensor_data";
}

void load_ros2_config(config::ConfigReader& reader, Ros2LiveConfig& out) {
  config::Section camera(reader, "ingest.live.ros2.camera");
  load_camera(camera, out.camera);
  config::Section radar(reader, "ingest.live.ros2.radar");
  load_topic(radar, out.radar.topic);
  load_fields(radar, out.radar.fields);
  config::Section gps(reader, "ingest.live.ros2.gps");
  load_topic(gps, out.gps);
  config::Section imu(reader, "ingest.live.ros2.imu");
  load_topic(imu, out.imu);
}

}  // namespace usvt::ingest
