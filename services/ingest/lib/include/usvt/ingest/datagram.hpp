#pragma once
// The usvt sensor datagram format (UDP) for radar points and IMU samples; specification in docs/ingest.md.
//
// Every datagram: a 12-byte header, then the payload. All integers and floats little-endian, floats IEEE 754.
//   off size  field
//   0   4     magic "USVD"
//   4   1     version (kDatagramVersion = 1)
//   5   1     type: 1 radar part, 2 IMU sample
//   6   2     payload length [bytes] (must equal the datagram size - 12)
//   8   4     datagram counter of the sender (+1 per datagram; gaps = loss)
// Radar part payload: 28-byte part header + point_count * 56-byte points.
//   0  i64 stamp_ns (sensor time, ns since the Unix epoch; 0 = none, the receiver stamps it)
//   8  u32 scan_id   12 u32 frame (camera frame index or 0)   16 u16 part_index   18 u16 part_count
//   20 u16 point_count (in this part)   22 u16 reserved (0)   24 u32 total_points (of the scan)
//   point: 12 x f32 (range, doppler, azimuth, elevation, power, x, y, z, comp_height, comp_velocity, u, v),
//          i32 instance, i16 label, u16 flags
// IMU payload: 104 bytes: i64 stamp_ns, 12 x f64 (pitch, roll, yaw [deg], angular velocity x/y/z [rad/s],
//          linear velocity x/y/z [m/s], magnetic field x/y/z [uT]).

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "usvt/types/sensor.hpp"

namespace usvt::ingest {

inline constexpr std::array<std::uint8_t, 4> kDatagramMagic = {'U', 'S', 'V', 'D'};
inline constexpr std::uint8_t kDatagramVersion = 1;
inline constexpr std::size_t kDatagramHeaderBytes = 12;
inline constexpr std::size_t kRadarPartHeaderBytes = 28;
inline constexpr std::size_t kRadarPointBytes = 56;
inline constexpr std::size_t kImuPayloadBytes = 104;
// An IPv4 datagram that fits one 1500-byte Ethernet frame (1500 - 20 IP - 8 UDP).
inline constexpr std::size_t kDefaultMaxDatagramBytes = 1472;

enum class DatagramType : std::uint8_t { kRadarPart = 1, kImuSample = 2 };

struct RadarPart {
  std::int64_t stamp_ns = 0;
  std::uint32_t scan_id = 0;
  std::uint32_t frame = 0;
  std::uint16_t part_index = 0;
  std::uint16_t part_count = 1;
  std::uint32_t total_points = 0;
  std::vector<RadarPoint> points;
};

struct ImuDatagram {
  ImuSample sample;  // sample.stamp_ns: 0 = none
};

struct Datagram {
  std::uint32_t counter = 0;
  std::variant<RadarPart, ImuDatagram> body;
};

enum class DatagramError {
  kTooShort,  // smaller than the header
  kBadMagic,
  kBadVersion,
  kUnknownType,
  kBadLength,  // payload length field disagrees with the size, or with the point count
  kBadPart,    // part_index >= part_count, part_count 0, or more points than total_points
};
const char* to_string(DatagramError error);

struct DatagramParse {
  std::optional<Datagram> datagram;
  std::optional<DatagramError> error;
};

DatagramParse parse_datagram(const std::uint8_t* data, std::size_t size);

// Serialization. The counter is the caller's (one per sender socket).
std::vector<std::uint8_t> serialize_imu(const ImuSample& sample, std::uint32_t counter);
// A scan as parts of at most `max_datagram_bytes` each (at least one part, also for a scan without points).
// `counter` is advanced by the number of datagrams.
std::vector<std::vector<std::uint8_t>> serialize_radar(
    const RadarScan& scan, std::uint32_t scan_id, std::uint32_t& counter,
    std::size_t max_datagram_bytes = kDefaultMaxDatagramBytes);

struct ReassemblyCounters {
  std::uint64_t parts = 0;
  std::uint64_t scans = 0;
  std::uint64_t incomplete_scans = 0;  // evicted with parts missing
  std::uint64_t duplicate_parts = 0;
  std::uint64_t inconsistent_parts =
      0;  // part_count/stamp/frame/total disagreeing with the scan's first part
};

// Collects the parts of radar scans; a scan is complete when all part_count parts are there. At most
// `max_pending_scans` scans are kept open; opening one more evicts the oldest (counted as incomplete).
class RadarReassembler {
 public:
  explicit RadarReassembler(std::size_t max_pending_scans = 4) : max_pending_(max_pending_scans) {}

  // The finished scan (stamp_ns = the part's, 0 when none) when `part` completes one.
  std::optional<RadarScan> add(RadarPart part);
  [[nodiscard]] const ReassemblyCounters& counters() const { return counters_; }

 private:
  struct Pending {
    RadarPart first;
    std::vector<std::optional<std::vector<RadarPoint>>> parts;
    std::size_t received = 0;
  };
  std::size_t max_pending_;
  std::deque<Pending> pending_;
  ReassemblyCounters counters_;
};

}  // namespace usvt::ingest
