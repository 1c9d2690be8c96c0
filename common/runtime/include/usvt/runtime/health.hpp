#pragma once
// Stage health: thread-safe counters and latency statistics a stage updates on its hot path, and a snapshot
// the runtime publishes periodically. No DDS in here.

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace usvt::runtime {

enum class StageState { kStarting, kRunning, kDegraded, kStopping };

struct TopicCounters {
  std::uint64_t received = 0;
  std::uint64_t lost = 0;  // gaps in the writer's seq numbers
  std::uint64_t late = 0;  // arrived after the stage had decided without them
};

struct HealthSnapshot {
  std::string stage;
  StageState state = StageState::kStarting;
  double uptime_s = 0.0;
  std::uint64_t processed = 0;
  std::uint64_t dropped = 0;
  std::uint64_t errors = 0;
  double latency_p50_ms = 0.0;
  double latency_p99_ms = 0.0;
  double latency_max_ms = 0.0;
  std::string status;
  std::vector<std::pair<std::string, std::uint64_t>> counters;
  std::vector<std::pair<std::string, TopicCounters>> topics;
};

class Health {
 public:
  explicit Health(std::string stage);

  void set_state(StageState state);
  void set_status(std::string text);
  void add_processed(std::uint64_t n = 1) { processed_.fetch_add(n, std::memory_order_relaxed); }
  void add_dropped(std::uint64_t n = 1) { dropped_.fetch_add(n, std::memory_order_relaxed); }
  void add_error(std::uint64_t n = 1) { errors_.fetch_add(n, std::memory_order_relaxed); }
  // A named counter ("jpeg_decode_failures"); created on first use.
  void add(const std::string& counter, std::uint64_t n = 1);
  void set(const std::string& counter, std::uint64_t value);
  // End-to-end or per-stage latency of one sample [ns]; the last 4096 feed the percentiles.
  void record_latency_ns(std::int64_t latency_ns);
  // Counts a received sample of an input topic from its writer's seq number; a jump counts the gap as lost.
  // A seq that goes backwards (writer restarted) resets the tracking.
  void record_received(const std::string& topic, std::uint64_t seq);
  void record_late(const std::string& topic, std::uint64_t n = 1);

  [[nodiscard]] HealthSnapshot snapshot() const;
  [[nodiscard]] std::uint64_t processed() const { return processed_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t counter(const std::string& name) const;
  [[nodiscard]] const std::string& stage() const { return stage_; }

 private:
  struct TopicTrack {
    TopicCounters counters;
    std::uint64_t last_seq = 0;
  };
  std::string stage_;
  std::int64_t start_ns_;
  std::atomic<std::uint64_t> processed_{0}, dropped_{0}, errors_{0};
  mutable std::mutex mutex_;
  StageState state_ = StageState::kStarting;
  std::string status_;
  std::map<std::string, std::uint64_t> counters_;
  std::map<std::string, TopicTrack> topics_;
  static constexpr std::size_t kLatencyWindow = 4096;
  std::vector<std::int64_t> latencies_;
  std::size_t latency_next_ = 0;
  std::int64_t latency_max_ = 0;
};

// Wall clock [ns since the Unix epoch] and a monotonic clock [ns].
std::int64_t wall_time_ns();
std::int64_t monotonic_ns();

}  // namespace usvt::runtime
