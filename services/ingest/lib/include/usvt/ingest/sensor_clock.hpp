#pragma once
// Stamping live samples. A sample carries the sensor's own time when the source gives one (NMEA UTC, datagram
// stamp_ns); otherwise it is stamped with the receive time minus the sensor's configured latency. The offset
// between the receive clock and the sensor clock (receive - sensor) is tracked as a running median, for
// health reports.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

namespace usvt::ingest {

struct SensorClockConfig {
  bool use_sensor_time = true;  // false: always receive time - latency, even when the sensor gives a time
  std::int64_t latency_ns = 0;  // [ns] receive time minus the true capture time, for receive-time stamping
  std::size_t offset_window = 101;  // samples in the running median
};

// Running median of the last `window` values.
class RunningMedian {
 public:
  explicit RunningMedian(std::size_t window) : window_(window == 0 ? 1 : window) {}
  void add(std::int64_t value);
  [[nodiscard]] std::optional<std::int64_t> median() const;
  [[nodiscard]] std::size_t size() const { return values_.size(); }

 private:
  std::size_t window_;
  std::deque<std::int64_t> values_;
};

class SensorStamper {
 public:
  explicit SensorStamper(SensorClockConfig config = {}) : config_(config), offsets_(config.offset_window) {}

  // The stamp to publish. `sensor_ns` is the sensor's time if it gave one (nullopt or 0 = none).
  std::int64_t stamp(std::optional<std::int64_t> sensor_ns, std::int64_t receive_ns);

  // Median of (receive - sensor) [ns] over the window; nullopt until a sensor time was seen.
  [[nodiscard]] std::optional<std::int64_t> offset_estimate_ns() const { return offsets_.median(); }
  [[nodiscard]] const SensorClockConfig& config() const { return config_; }

 private:
  SensorClockConfig config_;
  RunningMedian offsets_;
};

// CLOCK_REALTIME now [ns since the Unix epoch]: the receive clock of live sources.
std::int64_t realtime_now_ns();
// CLOCK_MONOTONIC now [ns]: the pacing clock of replay.
std::int64_t monotonic_now_ns();

}  // namespace usvt::ingest
