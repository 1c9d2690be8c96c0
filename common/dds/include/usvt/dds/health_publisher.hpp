#pragma once
// Publishes a stage's health (usvt/health) periodically from a thread of its own.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "usvt/dds/types.hpp"
#include "usvt/runtime/health.hpp"

namespace usvt::dds {

class HealthPublisher {
 public:
  static Expected<std::unique_ptr<HealthPublisher>> create(const Participant& participant,
                                                           runtime::Health& health,
                                                           std::chrono::milliseconds period);
  ~HealthPublisher();
  HealthPublisher(const HealthPublisher&) = delete;
  HealthPublisher& operator=(const HealthPublisher&) = delete;

  // Publishes one sample now (also done on every period and once on destruction).
  Status publish_now();

 private:
  HealthPublisher(Topic<usvt_msg_StageHealth> topic, Writer<usvt_msg_StageHealth> writer,
                  runtime::Health& health, std::chrono::milliseconds period);
  void run();

  Topic<usvt_msg_StageHealth> topic_;
  Writer<usvt_msg_StageHealth> writer_;
  runtime::Health& health_;
  std::chrono::milliseconds period_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

// Fills a StageHealth sample; strings are copied into `storage` (which must outlive the sample).
struct HealthSampleStorage {
  std::vector<usvt_msg_Counter> counters;
  std::vector<usvt_msg_TopicStats> topics;
};
void to_message(const runtime::HealthSnapshot& snapshot, usvt_msg_StageHealth& out,
                HealthSampleStorage& storage);

}  // namespace usvt::dds
