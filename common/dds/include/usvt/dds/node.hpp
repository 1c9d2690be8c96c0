#pragma once
// What every usvt DDS process shares: command-line options, the runtime, the participant and the health
// publisher. A stage's main() builds a Node, creates its endpoints, calls ready() and runs its loop.

#include <memory>
#include <string>

#include "usvt/dds/health_publisher.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/runtime/service.hpp"

namespace CLI {
class App;
}

namespace usvt::dds {

struct NodeOptions {
  std::string config;      // the stage's YAML configuration
  std::string dds_config;  // Cyclone XML (file path); empty: $CYCLONEDDS_URI
  int domain = -1;         // DDS domain id; -1: the configuration's default
  std::string log_level = "info";
  bool lockstep = false;  // replay paced by back-pressure: every topic uses the lockstep QoS profile
  int health_period_ms = 1000;
};

// Adds --config, --dds-config, --domain, --log-level, --lockstep, --health-period-ms.
void add_node_options(CLI::App& app, NodeOptions& options, bool config_required = true);

class Node {
 public:
  // Call first in main(): blocks the runtime's signals before any thread exists, creates the logger.
  Node(const std::string& stage, const NodeOptions& options);
  // Creates the participant and starts publishing health. Logs and returns the error on failure.
  [[nodiscard]] Status start();

  [[nodiscard]] runtime::Service& service() { return service_; }
  [[nodiscard]] runtime::Health& health() { return service_.health(); }
  [[nodiscard]] const Participant& participant() const { return *participant_; }
  [[nodiscard]] const NodeOptions& options() const { return options_; }
  // The profile for data topics: lockstep in lockstep mode, else `live`.
  [[nodiscard]] QosProfile data_qos(QosProfile live) const {
    return options_.lockstep ? QosProfile::kLockstep : live;
  }
  [[nodiscard]] const std::atomic<bool>* cancel_flag() const { return &cancel_; }

  // Lockstep only (a no-op otherwise): blocks until `writer` has `count` matched readers, so nothing this
  // stage writes is lost to a consumer that has not been discovered yet. kCancelled on shutdown.
  [[nodiscard]] Status wait_for_downstream(dds_entity_t writer, std::uint32_t count = 1) const;

 private:
  runtime::Service service_;
  NodeOptions options_;
  std::atomic<bool> cancel_{false};
  runtime::CallbackRegistration cancel_on_stop_;
  std::unique_ptr<Participant> participant_;
  std::unique_ptr<HealthPublisher> health_publisher_;
};

}  // namespace usvt::dds
