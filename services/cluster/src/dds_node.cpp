// usvt-cluster as a DDS process: synced frames in, one radar cluster list per camera frame out.
#include <CLI/CLI.hpp>

#include "dds_node.hpp"
#include "usvt/cluster/clusterer.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"

namespace usvt::cluster {

namespace {

void publish_health(runtime::Health& health, const ClusterHealth& h) {
  health.set("frames", h.frames);
  health.set("radar_less_frames", h.radar_less_frames);
  health.set("input_points", h.input_points);
  health.set("non_finite_dropped", h.non_finite_dropped);
  health.set("range_gated", h.range_gated);
  health.set("fov_gated", h.fov_gated);
  health.set("fov_warnings", h.fov_warnings);
  health.set("power_gated", h.power_gated);
  health.set("outliers_removed", h.outliers_removed);
  health.set("clusters", h.clusters);
  health.set("velocity_ill_conditioned", h.velocity_ill_conditioned);
}

}  // namespace

int run_dds_node(int argc, char** argv) {
  CLI::App app{"usvt-cluster: radar DBSCAN clustering stage (DDS process)"};
  dds::NodeOptions options;
  dds::add_node_options(app, options);
  unsigned downstream_readers = 1;
  app.add_option("--downstream-readers", downstream_readers, "lockstep: readers of the output to wait for")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  dds::Node node("cluster", options);
  auto& logger = log::get();

  auto config = dds::load_stage_config(
      options.config, [](config::ConfigReader& r) { return load_cluster_config(r, "cluster"); });
  if (!config) {
    logger.error("{}", config.status().to_string());
    return 2;
  }
  if (!node.start().is_ok()) return 3;

  const auto& p = node.participant();
  auto in_topic = dds::Topic<usvt_msg_SyncedFrame>::create(p, dds::topics::kSyncedFrame);
  auto out_topic = dds::Topic<usvt_msg_RadarClusters>::create(p, dds::topics::kClusters);
  if (!in_topic || !out_topic) {
    logger.error("creating DDS topics: {}", dds::first_error(in_topic, out_topic).to_string());
    return 3;
  }
  auto reader =
      dds::Reader<usvt_msg_SyncedFrame>::create(p, *in_topic, node.data_qos(dds::QosProfile::kReliable));
  auto writer =
      dds::Writer<usvt_msg_RadarClusters>::create(p, *out_topic, node.data_qos(dds::QosProfile::kReliable));
  auto waitset = dds::WaitSet::create(p);
  if (!reader || !writer || !waitset || !waitset->attach_reader(reader->handle(), 1).is_ok()) {
    logger.error("creating DDS endpoints failed: {}", dds::first_error(reader, writer, waitset).to_string());
    return 3;
  }
  auto registration_1 = node.service().on_stop([&] { waitset->wake(); });

  Clusterer clusterer(*config);
  std::uint64_t seq = 0;
  // Lockstep: take no input before the consumer of the output is there (its samples would be lost).
  if (!node.wait_for_downstream(writer->handle(), downstream_readers).is_ok()) return 0;
  node.service().ready("clustering");
  std::vector<dds::Owned<usvt_msg_SyncedFrame>> samples;
  while (!node.service().stop_requested()) {
    node.service().heartbeat();
    auto woke = waitset->wait(std::chrono::milliseconds(200));
    if (!woke) {
      logger.error("{}", woke.status().to_string());
      return 4;
    }
    samples.clear();
    if (auto taken = reader->take(samples, 8); !taken) {
      logger.error("{}", taken.status().to_string());
      node.health().add_error();
      continue;
    }
    for (auto& sample : samples) {
      node.health().record_received(dds::topics::kSyncedFrame, sample->header.seq);
      const SyncedFrame frame = dds::from_message(sample.get());
      const FrameClusters clusters = clusterer.process(frame);
      dds::ClustersMessage message;
      dds::to_message(clusters, {++seq, sample->header.source_stamp_ns}, message);
      if (auto s = writer->write(message.msg, node.cancel_flag()); !s.is_ok()) {
        if (s.code() == StatusCode::kCancelled) break;
        logger.error("{}", s.to_string());
        node.health().add_dropped();
        continue;
      }
      node.health().add_processed();
      node.health().record_latency_ns(runtime::wall_time_ns() - sample->header.source_stamp_ns);
    }
    publish_health(node.health(), clusterer.health());
  }
  logger.info("stopping after {} frames", node.health().processed());
  return 0;
}

}  // namespace usvt::cluster
