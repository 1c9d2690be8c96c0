#pragma once
// Decoding ROS 2 sensor messages (sensor_msgs/PointCloud2, Image, CompressedImage, NavSatFix, Imu) into
// usvt's sensor samples. No DDS here: the process (services/ingest/src/ros2_sources.hpp) takes the messages
// off the bus and hands their members over as the views below, so everything here is unit-tested and fuzzed
// on bytes. Every failure is kInvalidArgument (kUnsupported for an encoding or format usvt does not take)
// with a message naming the field; the caller adds the topic and counts it.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::ingest::ros2 {

// builtin_interfaces/Time.
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
// [ns since the epoch]; nullopt for the zero stamp (a driver that does not stamp) or nanosec >= 1e9.
[[nodiscard]] std::optional<std::int64_t> to_ns(Time time);
// The inverse, rounding towards minus infinity (nanosec always in 0..999999999); seconds outside int32 clamp.
[[nodiscard]] Time from_ns(std::int64_t ns);

// The DDS topic of a ROS 2 topic name: "/radar/points" and "radar/points" are "rt/radar/points"; a name that
// already starts with "rt/" is kept. Empty or "/" alone: kInvalidArgument.
[[nodiscard]] Expected<std::string> dds_topic_name(const std::string& ros_name);

// sensor_msgs/PointField.datatype.
enum class PointDatatype : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8,
};
// Size in bytes of a datatype value; 0 for values outside 1..8.
[[nodiscard]] std::size_t datatype_size(std::uint8_t datatype);

struct PointField {
  std::string name;
  std::uint32_t offset = 0;  // [bytes] within a point
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;  // elements; 0 is read as 1 (some drivers write 0), the first element is used
};

// The members of a sensor_msgs/PointCloud2; `data` is borrowed.
struct PointCloudView {
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  bool is_dense = false;
};

enum class AngleUnit { kDegrees, kRadians };

// Which PointCloud2 field fills which RadarPoint member (config keys ingest.live.ros2.radar.fields.*). An
// empty name leaves the member unmapped (0); a mapped name the cloud lacks is a bad layout.
struct RadarFieldMap {
  std::string x_m = "x";  // required
  std::string y_m = "y";  // required
  std::string z_m = "z";  // required
  std::string doppler_mps;
  std::string power_db;
  std::string range_m;
  std::string azimuth_deg;
  std::string elevation_deg;
  std::string comp_velocity_mps;
  std::string comp_height_m;
  AngleUnit angle_unit = AngleUnit::kDegrees;  // of the mapped azimuth/elevation fields
  // range/azimuth/elevation computed from x, y, z when not mapped: range = |p|, azimuth = atan2(y, x),
  // elevation = atan2(z, hypot(x, y)) [deg].
  bool derive_polar = true;
};

// Where one mapped member is in a point.
struct FieldSlot {
  bool mapped = false;
  std::uint32_t offset = 0;
  PointDatatype datatype = PointDatatype::kFloat32;
};

// A cloud's layout resolved against a map once per message: every slot checked to lie inside point_step.
struct CloudLayout {
  FieldSlot x, y, z, doppler, power, range, azimuth, elevation, comp_velocity, comp_height;
};

// Checks the layout: every mapped field present with a datatype 1..8 and offset + size <= point_step;
// point_step > 0 (unless the cloud is empty), row_step >= width * point_step, data holding
// (height - 1) * row_step + width * point_step bytes at least. The message names the field or member.
[[nodiscard]] Expected<CloudLayout> resolve_layout(const PointCloudView& cloud, const RadarFieldMap& map);

struct DecodedCloud {
  std::vector<RadarPoint> points;
  std::uint64_t invalid_points = 0;  // skipped: x, y or z not finite (NaN padding of organised clouds)
};

// resolve_layout, then every point (rows in order, row_step apart), in the cloud's byte order.
[[nodiscard]] Expected<DecodedCloud> decode_point_cloud(const PointCloudView& cloud,
                                                        const RadarFieldMap& map);

// The members of a sensor_msgs/Image; `data` is borrowed.
struct ImageView {
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::string encoding;    // bgr8, rgb8, mono8, bgra8, rgba8 are taken
  std::uint32_t step = 0;  // [bytes] per row, >= width * channels
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

// What the pipeline carries (ingest.live.ros2.camera.encoding).
struct ImageOutput {
  ImageEncoding encoding = ImageEncoding::kJpeg;
  int jpeg_quality = 90;  // 1..100
};

// A camera frame (stamp, frame index and sequence left to the caller) in the requested encoding.
[[nodiscard]] Expected<CameraFrame> decode_image(const ImageView& image, const ImageOutput& output);
// sensor_msgs/CompressedImage: JPEG ("jpeg", or image_transport's "<enc>; jpeg compressed <enc>") passed on
// as it is after a structural check (kJpeg output) or decoded to BGR8; PNG and other formats: kUnsupported.
[[nodiscard]] Expected<CameraFrame> decode_compressed_image(const std::string& format,
                                                            const std::uint8_t* data, std::size_t size,
                                                            const ImageOutput& output);

// sensor_msgs/NavSatFix (status.status < 0, no fix: valid false). Latitude/longitude must be finite and in
// range; an unknown (NaN) altitude becomes 0. Heading, speed and satellites are not in the message (0).
struct NavSatFixView {
  std::int8_t status = 0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
};
[[nodiscard]] Expected<GpsFix> decode_nav_sat_fix(const NavSatFixView& fix);

// sensor_msgs/Imu. Angular rates [rad/s] are taken as they are (the message's frame, REP 103: x forward, y
// left, z up). The orientation (unless orientation_covariance[0] is -1, "no estimate") becomes roll, pitch
// (about x and y, degrees) and yaw as a heading: clockwise from north, 0..360, from ROS's ENU yaw
// (counter-clockwise from east). Non-finite rates, or a zero or non-finite quaternion: kInvalidArgument.
struct ImuView {
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;
  bool has_orientation = true;
  double angular_velocity_radps[3] = {0.0, 0.0, 0.0};
};
[[nodiscard]] Expected<ImuSample> decode_imu(const ImuView& imu);

}  // namespace usvt::ingest::ros2
