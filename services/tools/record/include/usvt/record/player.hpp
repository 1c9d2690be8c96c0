#pragma once
// Plays an MCAP recording back onto a DDS domain, writing the stored raw CDR.

#include <dds/dds.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dds/endpoint.hpp"

namespace usvt::record {

struct PlayerOptions {
  std::string input;
  double rate = 1.0;            // playback speed factor (2: twice as fast)
  bool loop = false;            // start over at the end until stopped
  double start_offset_s = 0.0;  // skip this much from the recording's start [s]
  std::vector<std::string> topics;
  std::string regex;
  // Lockstep: no pacing; every sample is written reliably and acknowledged by the readers before the next.
  bool lockstep = false;
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  std::string dds_config;
  double discovery_s = 1.0;     // how long to look for readers (and their types) before playing [s]
  double wait_readers_s = 2.0;  // wait up to this long for each writer to match a reader [s]
};

struct PlayedTopic {
  std::string topic;
  std::string type_name;
  std::string type_source;  // "bus reader" or "compiled usvt type"
  std::uint64_t messages = 0;
  std::uint64_t failed = 0;    // rejected by the writer (e.g. bytes that do not fit the type)
  std::uint64_t restored = 0;  // stored as XCDR1, re-encoded into the writer's XCDR2 before writing
};

struct PlayerStats {
  std::vector<PlayedTopic> topics;
  std::vector<std::string> skipped;  // "topic: reason"
  std::uint64_t messages = 0;
  std::uint64_t loops = 0;
  double duration_s = 0.0;
};

// Plays until the end (or until `stop` with loop). The type for each topic comes from the readers already
// on the bus (their DCPSSubscription type information, found through usvt::bus as usvt-spy finds them);
// failing that, from the compiled usvt types by the schema's type name; topics with neither are skipped and
// listed. A sample stored in another XCDR version than the writer's data representation (the recorder stores
// XCDR1, usvt writers send XCDR2) is re-encoded first, giving back the bytes that were recorded from the
// wire; one that cannot be is counted as failed. The waits for readers and between paced samples are on a DDS
// waitset, woken by discovery news and by wake().
class Player {
 public:
  [[nodiscard]] Expected<PlayerStats> play(const PlayerOptions& options, const std::atomic<bool>& stop);
  // Wakes a running play() at once, from another thread (e.g. Service::on_stop, after setting `stop`).
  void wake();

 private:
  class WakeRegistration;
  std::mutex mutex_;
  dds::WaitSet* waitset_ = nullptr;  // of the running play(), under mutex_
};

}  // namespace usvt::record
