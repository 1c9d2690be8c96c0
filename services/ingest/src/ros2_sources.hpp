#pragma once
// usvt-ingest's ROS 2 sources: live camera, radar, GPS and IMU taken from ROS 2 drivers on the same DDS
// domain (sensor_msgs/Image or CompressedImage, PointCloud2, NavSatFix, Imu on "rt/..." topics,
// docs/ros2.md). Each is a CameraSource/RadarSource/GpsSource/ImuSource over one DDS reader; the messages are
// decoded by usvt/ingest/ros2_decode.hpp. A message that cannot be decoded is logged with the topic and the
// reason, counted (<sensor>_bad, <sensor>_ros2_rejected) and skipped.

#include "usvt/common/status.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/ingest/config.hpp"

namespace usvt::ingest_node {

// Opens a source for every enabled topic of `config` into `sources` (whose slot for that sensor must be
// empty: the configuration refuses a sensor with two sources). kDdsError naming the topic when a topic or
// reader cannot be created.
[[nodiscard]] Status open_ros2_sources(const dds::Participant& participant,
                                       const ingest::Ros2LiveConfig& config, ingest::LiveSources& sources);

}  // namespace usvt::ingest_node
