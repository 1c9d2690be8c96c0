#include "usvt/dds/health_publisher.hpp"

#include <unistd.h>

#include <cstring>

#include "usvt/common/log.hpp"

namespace usvt::dds {

namespace {

template <std::size_t N>
void copy_string(char (&dst)[N], const std::string& src) {
  const std::size_t n = std::min(src.size(), N - 1);
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

usvt_msg_StageState to_message(runtime::StageState s) {
  switch (s) {
    case runtime::StageState::kStarting:
      return usvt_msg_STAGE_STARTING;
    case runtime::StageState::kRunning:
      return usvt_msg_STAGE_RUNNING;
    case runtime::StageState::kDegraded:
      return usvt_msg_STAGE_DEGRADED;
    case runtime::StageState::kStopping:
      return usvt_msg_STAGE_STOPPING;
  }
  return usvt_msg_STAGE_STARTING;
}

}  // namespace

void to_message(const runtime::HealthSnapshot& snapshot, usvt_msg_StageHealth& out,
                HealthSampleStorage& storage) {
  std::memset(&out, 0, sizeof(out));
  copy_string(out.stage, snapshot.stage);
  char host[65] = {};
  ::gethostname(host, sizeof(host) - 1);
  copy_string(out.host, host);
  out.pid = static_cast<uint32_t>(::getpid());
  out.state = to_message(snapshot.state);
  out.stamp_ns = runtime::wall_time_ns();
  out.uptime_s = snapshot.uptime_s;
  out.processed = snapshot.processed;
  out.dropped = snapshot.dropped;
  out.errors = snapshot.errors;
  out.latency_p50_ms = snapshot.latency_p50_ms;
  out.latency_p99_ms = snapshot.latency_p99_ms;
  out.latency_max_ms = snapshot.latency_max_ms;
  copy_string(out.status, snapshot.status);
  storage.counters.resize(snapshot.counters.size());
  for (std::size_t i = 0; i < snapshot.counters.size(); ++i) {
    copy_string(storage.counters[i].name, snapshot.counters[i].first);
    storage.counters[i].value = snapshot.counters[i].second;
  }
  storage.topics.resize(snapshot.topics.size());
  for (std::size_t i = 0; i < snapshot.topics.size(); ++i) {
    copy_string(storage.topics[i].topic, snapshot.topics[i].first);
    storage.topics[i].received = snapshot.topics[i].second.received;
    storage.topics[i].lost = snapshot.topics[i].second.lost;
    storage.topics[i].late = snapshot.topics[i].second.late;
  }
  out.counters._buffer = storage.counters.data();
  out.counters._length = out.counters._maximum = static_cast<uint32_t>(storage.counters.size());
  out.counters._release = false;
  out.topics._buffer = storage.topics.data();
  out.topics._length = out.topics._maximum = static_cast<uint32_t>(storage.topics.size());
  out.topics._release = false;
}

Expected<std::unique_ptr<HealthPublisher>> HealthPublisher::create(const Participant& participant,
                                                                   runtime::Health& health,
                                                                   std::chrono::milliseconds period) {
  auto topic = Topic<usvt_msg_StageHealth>::create(participant, topics::kHealth);
  if (!topic) return topic.status();
  auto writer = Writer<usvt_msg_StageHealth>::create(participant, *topic, QosProfile::kReliable, 1);
  if (!writer) return writer.status();
  return std::unique_ptr<HealthPublisher>(
      new HealthPublisher(std::move(*topic), std::move(*writer), health, period));
}

HealthPublisher::HealthPublisher(Topic<usvt_msg_StageHealth> topic, Writer<usvt_msg_StageHealth> writer,
                                 runtime::Health& health, std::chrono::milliseconds period)
    : topic_(std::move(topic)), writer_(std::move(writer)), health_(health), period_(period) {
  thread_ = std::thread([this] { run(); });
}

HealthPublisher::~HealthPublisher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  (void)publish_now();
}

Status HealthPublisher::publish_now() {
  usvt_msg_StageHealth sample;
  HealthSampleStorage storage;
  to_message(health_.snapshot(), sample, storage);
  return writer_.write(sample);
}

void HealthPublisher::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    lock.unlock();
    if (auto s = publish_now(); !s.is_ok()) usvt::log::get().warn("health: {}", s.to_string());
    lock.lock();
    cv_.wait_for(lock, period_, [this] { return stop_; });
  }
}

}  // namespace usvt::dds
