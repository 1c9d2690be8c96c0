#pragma once
// Sends replayed radar scans and IMU samples as usvt datagrams (datagram.hpp) and GPS fixes as NMEA
// GGA/RMC/VTG text (one UDP datagram per fix) to UDP ports: the live path of ingest fed from a dataset. Used
// by the usvt-sensor-send tool and by tests.

#include <cstdint>
#include <string>

#include "usvt/common/status.hpp"
#include "usvt/ingest/datagram.hpp"
#include "usvt/ingest/io.hpp"
#include "usvt/ingest/replay_source.hpp"

namespace usvt::ingest {

struct SenderTargets {
  std::string host = "127.0.0.1";
  std::uint16_t radar_port = 0;  // 0: do not send this stream
  std::uint16_t imu_port = 0;
  std::uint16_t gps_port = 0;
  bool send_sensor_time = true;  // false: stamp_ns 0 in datagrams, so the receiver stamps on receipt
  std::size_t max_datagram_bytes = kDefaultMaxDatagramBytes;
  std::string nmea_talker = "GP";
};

struct SenderCounters {
  std::uint64_t radar_scans = 0;
  std::uint64_t radar_datagrams = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t gps_fixes = 0;
  std::uint64_t skipped = 0;  // camera frames and events for streams without a port
  std::uint64_t send_errors = 0;
};

class SensorSender {
 public:
  [[nodiscard]] static Expected<SensorSender> open(const SenderTargets& targets);

  // Sends one event (camera frames and end-of-sequence markers are ignored). A failed send is counted and
  // returned; the caller may go on.
  [[nodiscard]] Status send(const ReplayEvent& event);
  [[nodiscard]] const SenderCounters& counters() const { return counters_; }

 private:
  SensorSender(SenderTargets targets, UdpSocket socket)
      : targets_(std::move(targets)), socket_(std::move(socket)) {}
  Status send_bytes(std::uint16_t port, const std::uint8_t* data, std::size_t size);

  SenderTargets targets_;
  UdpSocket socket_;
  SenderCounters counters_;
  std::uint32_t radar_counter_ = 0;
  std::uint32_t imu_counter_ = 0;
  std::uint32_t scan_id_ = 0;
};

}  // namespace usvt::ingest
