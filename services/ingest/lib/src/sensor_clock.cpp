#include "usvt/ingest/sensor_clock.hpp"

#include <algorithm>
#include <chrono>
#include <vector>

namespace usvt::ingest {

void RunningMedian::add(std::int64_t value) {
  values_.push_back(value);
  while (values_.size() > window_)
    values_.pop_front();
}

std::optional<std::int64_t> RunningMedian::median() const {
  if (values_.empty()) return std::nullopt;
  std::vector<std::int64_t> sorted(values_.begin(), values_.end());
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  return *middle;
}

std::int64_t SensorStamper::stamp(std::optional<std::int64_t> sensor_ns, std::int64_t receive_ns) {
  if (sensor_ns && *sensor_ns != 0) {
    offsets_.add(receive_ns - *sensor_ns);
    if (config_.use_sensor_time) return *sensor_ns;
  }
  return receive_ns - config_.latency_ns;
}

std::int64_t realtime_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t monotonic_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace usvt::ingest
