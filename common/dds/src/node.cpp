#include "usvt/dds/node.hpp"

#include "usvt/dds/socket_buffers.hpp"

#include <CLI/CLI.hpp>

#include "usvt/common/log.hpp"
#include "usvt/dds/endpoint.hpp"

namespace usvt::dds {

void add_node_options(CLI::App& app, NodeOptions& options, bool config_required) {
  auto* config = app.add_option("--config", options.config, "the stage's YAML configuration");
  if (config_required) config->required();
  app.add_option("--dds-config", options.dds_config,
                 "Cyclone DDS XML configuration (default: $CYCLONEDDS_URI)");
  app.add_option("--domain", options.domain, "DDS domain id (default: the configuration's)");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error")->capture_default_str();
  app.add_flag("--lockstep", options.lockstep,
               "replay paced by back-pressure: lockstep QoS on every data topic");
  app.add_option("--health-period-ms", options.health_period_ms, "health sample period")
      ->capture_default_str();
}

Node::Node(const std::string& stage, const NodeOptions& options) : service_(stage), options_(options) {
  usvt::log::init("usvt-" + stage, options.log_level);
  cancel_on_stop_ = service_.on_stop([this] { cancel_.store(true); });
}

Status Node::start() {
  // Before the participant exists: Cyclone may refuse a "min" it cannot get, and this says why.
  const std::string config_name = options_.dds_config.empty() ? "$CYCLONEDDS_URI" : options_.dds_config;
  const auto rmem = read_proc_uint("/proc/sys/net/core/rmem_max");
  const auto wmem = read_proc_uint("/proc/sys/net/core/wmem_max");
  if (rmem && wmem) {
    const auto warnings = socket_buffer_warnings(
        parse_socket_buffer_request(cyclone_config_text(options_.dds_config)), *rmem, *wmem, config_name);
    for (const auto& w : warnings)
      log::get().warn("{}", w);
    if (!warnings.empty()) service_.health().set("socket_buffer_warnings", warnings.size());
  }
  ParticipantOptions p;
  p.domain_id = options_.domain < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(options_.domain);
  p.config = options_.dds_config;
  auto participant = Participant::create(p);
  if (!participant) {
    log::get().error("{}", participant.status().to_string());
    return participant.status();
  }
  participant_ = std::make_unique<Participant>(std::move(*participant));
  auto health = HealthPublisher::create(*participant_, service_.health(),
                                        std::chrono::milliseconds(options_.health_period_ms));
  if (!health) {
    log::get().error("{}", health.status().to_string());
    return health.status();
  }
  health_publisher_ = std::move(*health);
  log::get().info("DDS domain {} ({}), {} mode", participant_->domain_id(),
                  options_.dds_config.empty() ? "$CYCLONEDDS_URI" : options_.dds_config,
                  options_.lockstep ? "lockstep" : "live");
  return Status::ok();
}

Status Node::wait_for_downstream(dds_entity_t writer, std::uint32_t count) const {
  if (!options_.lockstep || count == 0) return Status::ok();
  for (;;) {
    const auto s = wait_for_matched(writer, true, count, std::chrono::seconds(5), &cancel_);
    if (s.code() != StatusCode::kTimeout) return s;
    log::get().info("waiting for {} reader(s) downstream", count);
  }
}

}  // namespace usvt::dds
