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
#include "usvt/dds/stage_loop.hpp"
#include "usvt/runtime/exit_codes.hpp"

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

// One pass: the synced frames there are (at most 8), each clustered and published.
dds::Pass cluster_frames(dds::Node& node, dds::Input<usvt_msg_SyncedFrame>& input,
                         dds::Writer<usvt_msg_RadarClusters>& writer, Clusterer& clusterer,
                         std::uint64_t& seq) {
  auto& health = node.health();
  for (auto& sample : dds::take_some(input, 8, health)) {
    health.record_received(dds::topics::kSyncedFrame, sample->header.seq);
    const SyncedFrame frame = dds::from_message(sample.get());
    const FrameClusters clusters = clusterer.process(frame);
    dds::ClustersMessage message;
    dds::to_message(clusters, {++seq, sample->header.source_stamp_ns}, message);
    message.msg.ego = sample->ego;  // passed on: the tracker needs no synced frames of its own
    const auto written = dds::write_output(node, writer, message.msg);
    if (written == dds::WriteResult::kCancelled) break;
    if (written == dds::WriteResult::kDropped) continue;
    health.add_processed();
    health.record_latency_ns(runtime::wall_time_ns() - sample->header.source_stamp_ns);
  }
  publish_health(health, clusterer.health());
  return dds::Pass::kContinue;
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
    return runtime::kExitUsage;
  }
  if (!node.start().is_ok()) return runtime::kExitDdsSetup;

  const auto& p = node.participant();
  const auto qos = node.data_qos(dds::QosProfile::kReliable);
  auto input = dds::make_input<usvt_msg_SyncedFrame>(p, dds::topics::kSyncedFrame, qos, 8);
  auto output = dds::make_output<usvt_msg_RadarClusters>(p, dds::topics::kClusters, qos);
  auto loop = dds::StageLoop::create(node);
  Status setup = dds::first_error(input, output, loop);
  if (setup.is_ok()) setup = loop->attach(input->reader.handle());
  if (!setup.is_ok()) {
    logger.error("creating DDS endpoints failed: {}", setup.to_string());
    return runtime::kExitDdsSetup;
  }

  Clusterer clusterer(*config);
  std::uint64_t seq = 0;
  const auto end = loop->run({"clustering", output->writer.handle(), downstream_readers}, [&](const auto&) {
    return cluster_frames(node, *input, output->writer, clusterer, seq);
  });
  if (end == dds::LoopEnd::kStopped) logger.info("stopping after {} frames", node.health().processed());
  return dds::exit_code(end);
}

}  // namespace usvt::cluster
