#pragma once
// Live radar, IMU and GPS sources. RadarSource/ImuSource/GpsSource are the adapter interfaces a vendor driver
// implements; the implementations here read the usvt datagram format (datagram.hpp) and NMEA 0183 (nmea.hpp).
// Every sample is stamped by a SensorStamper (sensor_clock.hpp). Bad input is counted and skipped, never
// fatal.

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/ingest/datagram.hpp"
#include "usvt/ingest/io.hpp"
#include "usvt/ingest/nmea.hpp"
#include "usvt/ingest/sensor_clock.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::ingest {

// Counters a source reports (mapped onto StageHealth counters by the process).
struct SourceHealth {
  std::string name;                                             // "radar", "imu", "gps"
  std::uint64_t samples = 0;                                    // published
  std::uint64_t errors = 0;                                     // bad input of any kind
  std::uint64_t reconnects = 0;                                 // device reopened
  std::optional<std::int64_t> clock_offset_ns;                  // receive - sensor, running median
  std::vector<std::pair<std::string, std::uint64_t>> counters;  // detail, e.g. ("bad_checksum", 3)
};

// Contract of all four: next() waits at most `timeout_ms` and returns nullopt when nothing arrived; an error
// only when the source cannot continue at all (the process then stops). Samples carry their final stamp.
// A camera: LiveCamera (VideoCapture) or a ROS 2 image topic (services/ingest/src/ros2_sources.hpp).
class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual Expected<std::optional<CameraFrame>> next(int timeout_ms) = 0;
  [[nodiscard]] virtual SourceHealth health() const = 0;
};

class RadarSource {
 public:
  virtual ~RadarSource() = default;
  virtual Expected<std::optional<RadarScan>> next(int timeout_ms) = 0;
  [[nodiscard]] virtual SourceHealth health() const = 0;
};

class ImuSource {
 public:
  virtual ~ImuSource() = default;
  virtual Expected<std::optional<ImuSample>> next(int timeout_ms) = 0;
  [[nodiscard]] virtual SourceHealth health() const = 0;
};

class GpsSource {
 public:
  virtual ~GpsSource() = default;
  virtual Expected<std::optional<GpsFix>> next(int timeout_ms) = 0;
  [[nodiscard]] virtual SourceHealth health() const = 0;
};

struct UdpListenConfig {
  std::string bind_address = "0.0.0.0";
  std::uint16_t port = 0;  // 0: ephemeral (tests)
  int receive_buffer_bytes = 4 * 1024 * 1024;
};

struct DatagramCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t malformed = 0;   // any DatagramError
  std::uint64_t wrong_type = 0;  // a valid datagram of the other type
  std::uint64_t gaps = 0;        // datagrams missing according to the sender's counter
};

struct UdpRadarConfig {
  UdpListenConfig listen;
  std::size_t max_pending_scans = 4;
  SensorClockConfig clock;
  std::string sequence = "live";
};

class UdpRadarSource final : public RadarSource {
 public:
  [[nodiscard]] static Expected<std::unique_ptr<UdpRadarSource>> open(const UdpRadarConfig& config);
  Expected<std::optional<RadarScan>> next(int timeout_ms) override;
  [[nodiscard]] SourceHealth health() const override;
  [[nodiscard]] std::uint16_t port() const { return socket_.local_port(); }

 private:
  UdpRadarSource(UdpRadarConfig config, UdpSocket socket);
  UdpRadarConfig config_;
  UdpSocket socket_;
  RadarReassembler reassembler_;
  SensorStamper stamper_;
  DatagramCounters counters_;
  std::optional<std::uint32_t> last_counter_;
  std::vector<std::uint8_t> buffer_;
};

struct UdpImuConfig {
  UdpListenConfig listen;
  SensorClockConfig clock;
};

class UdpImuSource final : public ImuSource {
 public:
  [[nodiscard]] static Expected<std::unique_ptr<UdpImuSource>> open(const UdpImuConfig& config);
  Expected<std::optional<ImuSample>> next(int timeout_ms) override;
  [[nodiscard]] SourceHealth health() const override;
  [[nodiscard]] std::uint16_t port() const { return socket_.local_port(); }

 private:
  UdpImuSource(UdpImuConfig config, UdpSocket socket);
  UdpImuConfig config_;
  UdpSocket socket_;
  SensorStamper stamper_;
  DatagramCounters counters_;
  std::uint64_t samples_ = 0;
  std::optional<std::uint32_t> last_counter_;
  std::vector<std::uint8_t> buffer_;
};

enum class GpsTransport { kSerial, kUdp };

struct NmeaGpsConfig {
  GpsTransport transport = GpsTransport::kSerial;
  std::string device = "/dev/ttyUSB0";  // serial
  int baud = 9600;
  UdpListenConfig listen;  // udp
  nmea::AssemblerOptions assembler;
  SensorClockConfig clock;
  double reopen_initial_s = 0.5;  // serial reopen backoff, doubling up to reopen_max_s
  double reopen_max_s = 10.0;
};

// NMEA GPS from a serial device (reopened with backoff when it disappears) or from UDP payloads holding NMEA
// text.
class NmeaGpsSource final : public GpsSource {
 public:
  // Serial: a device that is absent at start is not an error (it is retried); UDP: a bind failure is.
  [[nodiscard]] static Expected<std::unique_ptr<NmeaGpsSource>> open(const NmeaGpsConfig& config);
  Expected<std::optional<GpsFix>> next(int timeout_ms) override;
  [[nodiscard]] SourceHealth health() const override;
  [[nodiscard]] std::uint16_t port() const { return socket_ ? socket_->local_port() : 0; }
  [[nodiscard]] const nmea::NmeaCounters& nmea_counters() const { return stream_.counters(); }

 private:
  explicit NmeaGpsSource(NmeaGpsConfig config);
  void take(std::string_view bytes, std::int64_t receive_ns);
  bool ensure_serial_open(int timeout_ms);

  NmeaGpsConfig config_;
  std::optional<UdpSocket> socket_;
  std::optional<SerialPort> serial_;
  nmea::NmeaStream stream_;
  nmea::FixAssembler assembler_;
  SensorStamper stamper_;
  std::deque<GpsFix> ready_;
  std::uint64_t samples_ = 0;
  std::uint64_t reconnects_ = 0;
  std::uint64_t disconnects_ = 0;
  bool ever_opened_ = false;
  std::int64_t next_open_attempt_ns_ = 0;
  double backoff_s_ = 0.0;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace usvt::ingest
