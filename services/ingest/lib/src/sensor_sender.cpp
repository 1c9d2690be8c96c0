#include "usvt/ingest/sensor_sender.hpp"

#include "usvt/ingest/nmea.hpp"

namespace usvt::ingest {

Expected<SensorSender> SensorSender::open(const SenderTargets& targets) {
  auto socket = UdpSocket::sender();
  if (!socket) return socket.status();
  return SensorSender(targets, std::move(*socket));
}

Status SensorSender::send_bytes(std::uint16_t port, const std::uint8_t* data, std::size_t size) {
  Status status = socket_.send_to(targets_.host, port, data, size);
  if (!status) ++counters_.send_errors;
  return status;
}

Status SensorSender::send(const ReplayEvent& event) {
  if (const auto* scan = std::get_if<RadarScan>(&event); scan && targets_.radar_port != 0) {
    RadarScan copy;
    const RadarScan* to_send = scan;
    if (!targets_.send_sensor_time) {
      copy = *scan;
      copy.stamp_ns = 0;
      to_send = &copy;
    }
    const auto datagrams = serialize_radar(*to_send, scan_id_++, radar_counter_, targets_.max_datagram_bytes);
    for (const auto& datagram : datagrams) {
      USVT_RETURN_IF_ERROR(send_bytes(targets_.radar_port, datagram.data(), datagram.size()));
      ++counters_.radar_datagrams;
    }
    ++counters_.radar_scans;
    return Status::ok();
  }
  if (const auto* imu = std::get_if<ImuSample>(&event); imu && targets_.imu_port != 0) {
    ImuSample sample = *imu;
    if (!targets_.send_sensor_time) sample.stamp_ns = 0;
    const auto datagram = serialize_imu(sample, imu_counter_++);
    USVT_RETURN_IF_ERROR(send_bytes(targets_.imu_port, datagram.data(), datagram.size()));
    ++counters_.imu_samples;
    return Status::ok();
  }
  if (const auto* fix = std::get_if<GpsFix>(&event); fix && targets_.gps_port != 0) {
    const std::string text = nmea::format_fix(*fix, targets_.nmea_talker);
    USVT_RETURN_IF_ERROR(
        send_bytes(targets_.gps_port, reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
    ++counters_.gps_fixes;
    return Status::ok();
  }
  ++counters_.skipped;
  return Status::ok();
}

}  // namespace usvt::ingest
