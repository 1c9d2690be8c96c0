#pragma once
// Move-only RAII ownership of Cyclone DDS entities, the QoS profiles of usvt, and Status from DDS return
// codes.

#include <dds/dds.h>

#include <chrono>
#include <memory>
#include <string>

#include "usvt/common/status.hpp"

namespace usvt::dds {

// kDdsError carrying dds_strretcode() text and what was being done.
Status dds_error(dds_return_t rc, const std::string& what);

// Owns one entity handle; deleting it deletes its children (Cyclone semantics).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(other.release()) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = other.release();
    }
    return *this;
  }
  [[nodiscard]] dds_entity_t handle() const { return handle_; }
  [[nodiscard]] bool valid() const { return handle_ > 0; }
  dds_entity_t release() {
    const dds_entity_t h = handle_;
    handle_ = 0;
    return h;
  }
  void reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

// Named QoS profiles (docs/architecture.md):
// - kSensor: best effort, volatile, keep last `depth`; live sensor streams where the newest sample matters.
// - kLockstep: reliable, volatile, keep all, bounded queues; a replay blocks the writer instead of dropping.
// - kLatched: reliable, transient local, keep last 1; state a late joiner must get at once (calibration,
//   snapshots).
// - kReliable: reliable, volatile, keep last `depth`; results and health in live runs.
enum class QosProfile { kSensor, kLockstep, kLatched, kReliable };

const char* to_string(QosProfile profile);
// Parses "sensor", "lockstep", "latched", "reliable".
Expected<QosProfile> parse_qos_profile(const std::string& name);

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

// The least a kLockstep reader or writer holds: ingest's flow control (at most 24 frames in flight beyond
// the tracker, usvt/ingest/flow_window.hpp) then never fills a queue, so no lockstep write has to block.
inline constexpr int kLockstepMinSamples = 64;

// depth: history depth for keep-last profiles, and the queue bound (max samples, at least
// kLockstepMinSamples) for kLockstep.
QosPtr make_qos(QosProfile profile, int depth = 8);

}  // namespace usvt::dds
