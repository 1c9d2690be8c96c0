#include "usvt/runtime/health.hpp"

#include <algorithm>
#include <chrono>

namespace usvt::runtime {

std::int64_t wall_time_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Health::Health(std::string stage) : stage_(std::move(stage)), start_ns_(monotonic_ns()) {
  latencies_.reserve(kLatencyWindow);
}

void Health::set_state(StageState state) {
  std::lock_guard<std::mutex> lock(mutex_);
  state_ = state;
}

void Health::set_status(std::string text) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(text);
}

void Health::add(const std::string& counter, std::uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_[counter] += n;
}

void Health::set(const std::string& counter, std::uint64_t value) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_[counter] = value;
}

std::uint64_t Health::counter(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = counters_.find(name);
  return it == counters_.end() ? 0 : it->second;
}

void Health::record_latency_ns(std::int64_t latency_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (latencies_.size() < kLatencyWindow) {
    latencies_.push_back(latency_ns);
  } else {
    latencies_[latency_next_] = latency_ns;
  }
  latency_next_ = (latency_next_ + 1) % kLatencyWindow;
  latency_max_ = std::max(latency_max_, latency_ns);
}

void Health::record_received(const std::string& topic, std::uint64_t seq) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& track = topics_[topic];
  track.counters.received += 1;
  if (track.last_seq != 0 && seq > track.last_seq + 1) track.counters.lost += seq - track.last_seq - 1;
  track.last_seq = seq;
}

void Health::record_late(const std::string& topic, std::uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  topics_[topic].counters.late += n;
}

HealthSnapshot Health::snapshot() const {
  HealthSnapshot s;
  s.stage = stage_;
  s.uptime_s = static_cast<double>(monotonic_ns() - start_ns_) * 1e-9;
  s.processed = processed_.load(std::memory_order_relaxed);
  s.dropped = dropped_.load(std::memory_order_relaxed);
  s.errors = errors_.load(std::memory_order_relaxed);
  std::vector<std::int64_t> sorted;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    s.state = state_;
    s.status = status_;
    s.counters.assign(counters_.begin(), counters_.end());
    for (const auto& [name, track] : topics_)
      s.topics.emplace_back(name, track.counters);
    sorted = latencies_;
    s.latency_max_ms = static_cast<double>(latency_max_) * 1e-6;
  }
  if (!sorted.empty()) {
    std::sort(sorted.begin(), sorted.end());
    const auto at = [&](double q) {
      const auto index = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
      return static_cast<double>(sorted[index]) * 1e-6;
    };
    s.latency_p50_ms = at(0.50);
    s.latency_p99_ms = at(0.99);
  }
  return s;
}

}  // namespace usvt::runtime
