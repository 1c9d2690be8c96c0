// usvt-foxglove: a Foxglove WebSocket server (foxglove.websocket.v1) for the running bus. It reads every
// topic on the bus with best-effort readers (so the pipeline never waits for it) and serves the same channels
// as a recording made with `usvt-record --all --foxglove`: each topic as omgidl + cdr (XCDR1, as the recorder
// stores it) and the Foxglove channels made from them (usvt::foxglove: camera, detections, tracks, projected
// radar, radar cloud, bird's-eye clusters and tracks, the radar-camera transform) as JSON. Each viewer has a
// bounded queue: a slow one loses frames (counted in the health and the log), the bus side never blocks.
//   usvt-foxglove [--port 8765] [--address 127.0.0.1] [--domain N] [--dds-config FILE]
//                 [--queue-frames 64] [--queue-mb 32] [--log-level info]
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "usvt/bus/cdr.hpp"
#include "usvt/bus/discovery.hpp"
#include "usvt/bus/reader.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/health_publisher.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/foxglove/convert.hpp"
#include "usvt/foxglove/schemas.hpp"
#include "usvt/record/compiled_types.hpp"
#include "usvt/record/schemas.hpp"
#include "usvt/record/xcdr.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/runtime/health.hpp"
#include "usvt/runtime/service.hpp"
#include "ws_server.hpp"

namespace {

namespace bus = usvt::bus;
namespace fox = usvt::foxglove;

constexpr std::size_t kTakeBatch = 32;
constexpr std::int32_t kReaderDepth = 8;  // keep-last: a viewer wants the newest samples
constexpr int kMaxAttempts = 3;
constexpr std::uint32_t kFirstRawChannel = 1000;  // ids of the topic channels; the Foxglove ones are 1..N

std::vector<fox::AdvertisedChannel> advertised_channels() {
  std::vector<fox::AdvertisedChannel> out;
  for (std::size_t i = 0; i < fox::channels().size(); ++i) {
    const fox::Channel& c = fox::channels()[i];
    out.push_back({static_cast<std::uint32_t>(i + 1), c.topic, "json", c.schema,
                   fox::json_schema(c.schema).value_or("{}"), "jsonschema"});
  }
  return out;
}

// The usvt source topics on the bus: a raw reader per topic once a writer is seen, samples converted and
// handed to the server.
class BusSources {
 public:
  BusSources(dds_entity_t participant, usvt::dds::WaitSet& waitset, fox::WsServer& server,
             usvt::runtime::Health& health)
      : participant_(participant), waitset_(waitset), server_(server), health_(health) {}

  void open_new(const bus::Discovery& discovery) {
    for (const auto& [guid, endpoint] : discovery.endpoints()) {
      const std::string& name = endpoint.topic;
      if (!endpoint.is_writer || name.rfind("DCPS", 0) == 0 || readers_.count(name) != 0 ||
          given_up_.count(name) != 0)
        continue;
      const usvt::Status st = open(endpoint, discovery);
      if (st.is_ok()) continue;
      usvt::log::get().warn("{}", st.to_string());
      if (++attempts_[name] >= kMaxAttempts) given_up_.insert(name);
    }
  }

  [[nodiscard]] usvt::Status drain() {
    for (auto& [name, reader] : readers_) {
      for (;;) {
        samples_.clear();
        const auto n = reader.take(samples_, kTakeBatch);
        if (!n) return n.status();
        for (const bus::RawSample& s : samples_)
          if (s.valid_data) forward(name, reader, s);
        if (*n < kTakeBatch) break;
      }
    }
    return usvt::Status::ok();
  }

 private:
  usvt::Status open(const bus::EndpointInfo& writer, const bus::Discovery& discovery) {
    const bool latched = writer.qos.durability != bus::Durability::kVolatile;
    bus::RawReaderOptions ro;
    // Best effort: a viewer never holds up a reliable writer; the latched calibration reliably, to get it.
    ro.reliability = latched ? bus::Reliability::kReliable : bus::Reliability::kBestEffort;
    ro.durability = latched ? bus::Durability::kTransientLocal : bus::Durability::kVolatile;
    ro.depth = kReaderDepth;
    ro.type_timeout = DDS_SECS(3);
    ro.observer = true;  // a viewer: never counted by a stage waiting for its readers
    // Cyclone 0.10 cannot build some types from type objects (keyed ones such as StageHealth).
    ro.compiled_type = [](const std::string& type) { return usvt::record::compiled_usvt_type(type); };
    auto reader = bus::RawReader::create(participant_, writer, discovery.endpoints_of(writer.topic), ro);
    if (!reader) return reader.status();
    if (!reader->type()) return usvt::error(usvt::StatusCode::kUnsupported, writer.topic + ": no type tree");
    USVT_RETURN_IF_ERROR(
        waitset_.attach_reader(reader->reader(), static_cast<dds_attach_t>(readers_.size() + 1)));
    const std::uint32_t id = kFirstRawChannel + static_cast<std::uint32_t>(readers_.size());
    const auto text = usvt::record::usvt_idl_schema(writer.type_name);
    server_.add_channel(
        {id, writer.topic, "cdr", writer.type_name, text ? *text : bus::idl_text(*reader->type()), "omgidl"});
    usvt::log::get().info("reading '{}' ({}), channel {}", writer.topic, writer.type_name, id);
    raw_ids_[writer.topic] = id;
    readers_.emplace(writer.topic, std::move(*reader));
    return usvt::Status::ok();
  }

  void forward(const std::string& topic, const bus::RawReader& reader, const bus::RawSample& s) {
    // The topic as recorded: XCDR1 when it converts (every CDR reader reads it), else as received.
    auto xcdr1 = usvt::record::transcode_cdr(s.bytes.data(), s.bytes.size(), *reader.type(),
                                             usvt::record::CdrVersion::kXcdr1);
    const std::vector<std::uint8_t>& raw = xcdr1 ? *xcdr1 : s.bytes;
    server_.publish(raw_ids_.at(topic), static_cast<std::uint64_t>(s.reception_ns),
                    std::string(raw.begin(), raw.end()));
    if (!fox::is_source(topic)) return;
    const auto value = bus::decode_cdr(s.bytes.data(), s.bytes.size(), *reader.type(), fox::decode_options());
    auto messages = value ? converter_.convert(topic, *value, s.source_timestamp_ns)
                          : usvt::Expected<std::vector<fox::Message>>(value.status());
    if (!messages) {
      health_.add_error();
      if (warned_.insert(topic).second)
        usvt::log::get().warn("'{}': {}", topic, messages.status().to_string());
      return;
    }
    health_.add_processed();
    for (fox::Message& m : *messages)
      server_.publish(static_cast<std::uint32_t>(m.channel + 1), static_cast<std::uint64_t>(s.reception_ns),
                      std::move(m.json));
  }

  dds_entity_t participant_;
  usvt::dds::WaitSet& waitset_;
  fox::WsServer& server_;
  usvt::runtime::Health& health_;
  fox::Converter converter_;
  std::map<std::string, bus::RawReader> readers_;
  std::map<std::string, std::uint32_t> raw_ids_;
  std::map<std::string, int> attempts_;
  std::set<std::string> given_up_;
  std::set<std::string> warned_;
  std::vector<bus::RawSample> samples_;
};

void report(const fox::WsServer& server, usvt::runtime::Health& health) {
  const fox::WsServerStats st = server.stats();
  health.set("clients", st.clients);
  health.set("frames_sent", st.sent);
  health.set("frames_dropped", st.dropped);
  health.set("bad_requests", st.bad_requests);
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-foxglove")) return 0;
  CLI::App app{"usvt-foxglove: Foxglove WebSocket server (foxglove.websocket.v1) for the usvt bus"};
  fox::WsServerOptions ws;
  int domain = -1;
  std::string dds_config;
  std::string level = "info";
  double queue_mb = 32.0;
  app.add_option("--port", ws.port, "TCP port (0: any free port, printed)");
  app.add_option("--address", ws.address, "address to listen on (0.0.0.0: every interface)");
  app.add_option("--queue-frames", ws.queue_frames, "per-viewer queue bound [messages]")
      ->check(CLI::PositiveNumber);
  app.add_option("--queue-mb", queue_mb, "per-viewer queue bound [MiB]")->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--dds-config", dds_config, "Cyclone DDS configuration file");
  app.add_option("--log-level", level, "trace, debug, info, warn, error");
  CLI11_PARSE(app, argc, argv);
  ws.queue_bytes = static_cast<std::size_t>(queue_mb * 1024.0 * 1024.0);

  usvt::runtime::Service service("foxglove");
  usvt::log::init("usvt-foxglove", level);
  auto& log = usvt::log::get();
  auto participant = usvt::dds::Participant::create(
      {domain >= 0 ? static_cast<dds_domainid_t>(domain) : DDS_DOMAIN_DEFAULT, dds_config});
  if (!participant) {
    log.error("{}", participant.status().to_string());
    return usvt::runtime::kExitDdsSetup;
  }
  auto discovery = bus::Discovery::create(participant->handle());
  auto waitset = usvt::dds::WaitSet::create(*participant);
  if (!discovery || !waitset || !discovery->attach(*waitset, 0).is_ok()) {
    log.error("bus discovery could not be set up");
    return usvt::runtime::kExitDdsSetup;
  }
  auto server = fox::WsServer::start(ws, advertised_channels());
  if (!server) {
    log.error("{}", server.status().to_string());
    return usvt::runtime::kExitFailure;
  }
  std::printf("usvt-foxglove listening on ws://%s:%u\n", ws.address.c_str(),
              static_cast<unsigned>((*server)->port()));
  std::fflush(stdout);

  usvt::runtime::Health health("foxglove");
  auto health_publisher = usvt::dds::HealthPublisher::create(*participant, health, std::chrono::seconds(1));
  if (!health_publisher) log.warn("no health published: {}", health_publisher.status().to_string());
  std::atomic<bool> stop{false};
  const auto on_stop = service.on_stop([&] {
    stop.store(true, std::memory_order_release);
    waitset->wake();
  });
  health.set_state(usvt::runtime::StageState::kRunning);
  BusSources sources(participant->handle(), *waitset, **server, health);
  int code = 0;
  while (!stop.load(std::memory_order_acquire)) {
    const auto woken = waitset->wait(std::chrono::milliseconds(100));
    const auto news = discovery->poll();
    if (!woken || !news) {
      log.error("{}", (!woken ? woken.status() : news.status()).to_string());
      code = usvt::runtime::kExitDdsFailure;
      break;
    }
    sources.open_new(*discovery);
    const usvt::Status drained = sources.drain();
    if (!drained.is_ok()) {
      log.error("{}", drained.to_string());
      code = usvt::runtime::kExitDdsFailure;
      break;
    }
    report(**server, health);
  }
  (*server)->stop();
  report(**server, health);
  const fox::WsServerStats st = (*server)->stats();
  std::printf(
      "usvt-foxglove: %llu connections, %llu message frames sent, %llu dropped from full viewer queues, "
      "%llu bad client messages\n",
      static_cast<unsigned long long>(st.accepted), static_cast<unsigned long long>(st.sent),
      static_cast<unsigned long long>(st.dropped), static_cast<unsigned long long>(st.bad_requests));
  return code;
}
