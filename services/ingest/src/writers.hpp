#pragma once
// The DDS writers of usvt-ingest: the four sensor topics, the latched sequence info and end-of-sequence.

#include <utility>

#include "usvt/dds/node.hpp"

namespace usvt::ingest_node {

struct Writers {
  dds::Topic<usvt_msg_CameraImage> camera_topic;
  dds::Topic<usvt_msg_RadarScan> radar_topic;
  dds::Topic<usvt_msg_GpsFix> gps_topic;
  dds::Topic<usvt_msg_ImuSample> imu_topic;
  dds::Topic<usvt_msg_SequenceInfo> info_topic;
  dds::Topic<usvt_msg_EndOfSequence> eos_topic;
  dds::Writer<usvt_msg_CameraImage> camera;
  dds::Writer<usvt_msg_RadarScan> radar;
  dds::Writer<usvt_msg_GpsFix> gps;
  dds::Writer<usvt_msg_ImuSample> imu;
  dds::Writer<usvt_msg_SequenceInfo> info;
  dds::Writer<usvt_msg_EndOfSequence> eos;
};

template <typename T>
Expected<std::pair<dds::Topic<T>, dds::Writer<T>>> make_writer(const dds::Participant& p, const char* name,
                                                               dds::QosProfile qos) {
  auto topic = dds::Topic<T>::create(p, name);
  if (!topic) return topic.status();
  auto writer = dds::Writer<T>::create(p, *topic, qos, 16);
  if (!writer) return writer.status();
  return std::make_pair(std::move(*topic), std::move(*writer));
}

// Sensor topics with the sensor profile (lockstep profile under --lockstep), the info latched.
inline Expected<Writers> make_writers(const dds::Node& node) {
  const auto& p = node.participant();
  const auto sensor = node.data_qos(dds::QosProfile::kSensor);
  auto camera = make_writer<usvt_msg_CameraImage>(p, dds::topics::kCameraImage, sensor);
  auto radar = make_writer<usvt_msg_RadarScan>(p, dds::topics::kRadarScan, sensor);
  auto gps = make_writer<usvt_msg_GpsFix>(p, dds::topics::kGpsFix, sensor);
  auto imu = make_writer<usvt_msg_ImuSample>(p, dds::topics::kImuSample, sensor);
  auto info = make_writer<usvt_msg_SequenceInfo>(p, dds::topics::kSequenceInfo, dds::QosProfile::kLatched);
  auto eos = make_writer<usvt_msg_EndOfSequence>(p, dds::topics::kEndOfSequence,
                                                 node.data_qos(dds::QosProfile::kReliable));
  if (!camera) return camera.status();
  if (!radar) return radar.status();
  if (!gps) return gps.status();
  if (!imu) return imu.status();
  if (!info) return info.status();
  if (!eos) return eos.status();
  return Writers{std::move(camera->first),  std::move(radar->first),  std::move(gps->first),
                 std::move(imu->first),     std::move(info->first),   std::move(eos->first),
                 std::move(camera->second), std::move(radar->second), std::move(gps->second),
                 std::move(imu->second),    std::move(info->second),  std::move(eos->second)};
}

}  // namespace usvt::ingest_node
