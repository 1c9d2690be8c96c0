// usvt-ingest: replays a dataset sequence (USVTrack layout) onto the camera, radar, GPS and IMU topics, in
// timestamp order across sensors, paced in real time or in lockstep (back-pressure, with flow control against
// the tracker's output), then an end-of-sequence (replay_node.hpp); or, in live mode, publishes live sensors
// (camera, UDP radar/IMU datagrams, NMEA GPS) as they arrive (live_node.hpp).

#include <CLI/CLI.hpp>

#include <chrono>
#include <optional>

#include "live_node.hpp"
#include "replay_node.hpp"
#include "ros2_sources.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/ingest/config.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace {

struct LiveOverrides {
  std::string mode;
  std::string camera_source;
  int radar_port = 0, imu_port = 0, gps_port = 0, gps_baud = 0;
  std::string gps_device;
};

// Command-line live settings over the file's; a source named on the command line is enabled.
void apply(const LiveOverrides& o, usvt::ingest::LiveConfig& live) {
  if (!o.camera_source.empty()) {
    live.camera_enabled = true;
    live.camera.source = o.camera_source;
  }
  if (o.radar_port > 0) {
    live.radar_enabled = true;
    live.radar.listen.port = static_cast<std::uint16_t>(o.radar_port);
  }
  if (o.imu_port > 0) {
    live.imu_enabled = true;
    live.imu.listen.port = static_cast<std::uint16_t>(o.imu_port);
  }
  if (o.gps_port > 0) {
    live.gps_enabled = true;
    live.gps.transport = usvt::ingest::GpsTransport::kUdp;
    live.gps.listen.port = static_cast<std::uint16_t>(o.gps_port);
  }
  if (!o.gps_device.empty()) {
    live.gps_enabled = true;
    live.gps.transport = usvt::ingest::GpsTransport::kSerial;
    live.gps.device = o.gps_device;
  }
  if (o.gps_baud > 0) live.gps.baud = o.gps_baud;
}

// The command line: the node's options, the replay's and live mode's overrides of the configuration file.
struct Options {
  usvt::dds::NodeOptions node;
  std::string dataset, sequence;
  double rate = 0.0, start_offset = -1.0, duration = -1.0;  // [s]
  double wait_timeout_s = 30.0;                             // [s]
  bool loop = false, quiet = false;
  int flow_window = -1;
  unsigned passes = 0;
  std::int64_t wall_epoch_ns = 0;  // [ns since 1970]
  unsigned camera_readers = 2, radar_readers = 1, nav_readers = 1, eos_readers = 1, info_readers = 1;
  LiveOverrides live;
};

void add_options(CLI::App& app, Options& o) {
  usvt::dds::add_node_options(app, o.node);
  app.add_option("--dataset", o.dataset, "dataset root (overrides ingest.replay.dataset_root)");
  app.add_option("--seq", o.sequence, "sequence name (overrides ingest.replay.sequence)");
  app.add_option("--rate", o.rate, "real-time speed factor (overrides ingest.replay.rate)");
  app.add_flag("--loop", o.loop, "repeat the sequence forever");
  app.add_option("--passes", o.passes, "replay the sequence this many times (overrides --loop)")
      ->check(CLI::PositiveNumber);
  app.add_option("--flow-window", o.flow_window,
                 "lockstep: camera frames in flight beyond the tracker's last output, 0: no flow control "
                 "(overrides ingest.replay.flow.window_frames)")
      ->check(CLI::Range(0, static_cast<int>(usvt::ingest::kMaxFlowWindowFrames)));
  app.add_option("--start-offset", o.start_offset, "skip this much from the first stamp [s]");
  app.add_option("--duration", o.duration, "replay this much [s]");
  app.add_option("--camera-readers", o.camera_readers, "wait for this many camera readers before starting")
      ->capture_default_str();
  app.add_option("--radar-readers", o.radar_readers, "... radar readers")->capture_default_str();
  app.add_option("--nav-readers", o.nav_readers, "... GPS and IMU readers")->capture_default_str();
  app.add_option("--eos-readers", o.eos_readers, "... end-of-sequence readers")->capture_default_str();
  app.add_option("--info-readers", o.info_readers,
                 "lockstep: ... sequence-info readers, which acknowledge it before the first sample")
      ->capture_default_str();
  app.add_option("--wait-timeout", o.wait_timeout_s, "how long to wait for readers [s]")
      ->capture_default_str();
  app.add_flag("--quiet", o.quiet, "no progress line on the terminal");
  app.add_option(
      "--wall-epoch-ns", o.wall_epoch_ns,
      "real time: the replay starts at this wall time [ns since 1970]; started later (e.g. restarted), "
      "it skips what it missed, as a live sensor would");
  app.add_option("--mode", o.live.mode, "replay | live (overrides ingest.mode)")
      ->check(CLI::IsMember({"replay", "live"}));
  app.add_option(
      "--camera-source", o.live.camera_source,
      "live: V4L2 index or /dev/videoN, GStreamer pipeline, rtsp:// URL or video file (enables it)");
  app.add_option("--radar-port", o.live.radar_port, "live: UDP port of radar datagrams (enables radar)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--imu-port", o.live.imu_port, "live: UDP port of IMU datagrams (enables IMU)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--gps-port", o.live.gps_port, "live: UDP port of NMEA sentences (enables GPS over UDP)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--gps-device", o.live.gps_device, "live: serial device of the NMEA receiver (enables GPS)");
  app.add_option("--gps-baud", o.live.gps_baud, "live: serial baud rate")->check(CLI::PositiveNumber);
}

std::chrono::milliseconds wait_timeout(const Options& o) {
  return std::chrono::milliseconds(static_cast<long>(o.wait_timeout_s * 1000));
}

// Live mode: the command line's sources over the file's, opened before the node starts. A live sensor does
// not wait for consumers, unless reader counts are given on the command line.
int run_live(usvt::dds::Node& node, const CLI::App& app, const Options& o,
             usvt::ingest::IngestConfig& config) {
  auto& logger = usvt::log::get();
  apply(o.live, config.live);
  const auto& l = config.live;
  if (!l.camera_enabled && !l.radar_enabled && !l.imu_enabled && !l.gps_enabled && !l.ros2.any_enabled()) {
    logger.error(
        "{}: live mode with no source enabled (ingest.live.*.enabled, ingest.live.ros2.*.enabled or "
        "--camera-source, ...)",
        o.node.config);
    return usvt::runtime::kExitUsage;
  }
  auto sources = usvt::ingest::open_live_sources(config.live);
  if (!sources) {
    logger.error("{}", sources.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  if (!node.start().is_ok()) return usvt::runtime::kExitDdsSetup;
  // ROS 2 topics need the participant; a sensor named on the command line and in ingest.live.ros2 keeps the
  // command line's source.
  usvt::ingest::Ros2LiveConfig ros2 = l.ros2;
  if (sources->camera) ros2.camera.topic.enabled = false;
  if (sources->radar) ros2.radar.topic.enabled = false;
  if (sources->imu) ros2.imu.enabled = false;
  if (sources->gps) ros2.gps.enabled = false;
  if (const auto s = usvt::ingest_node::open_ros2_sources(node.participant(), ros2, *sources); !s.is_ok()) {
    logger.error("{}", s.to_string());
    return usvt::runtime::kExitDdsSetup;
  }
  // Health reports each source's assumed latency from the live configuration: the ROS 2 topic's when it is
  // the source.
  auto& live = config.live;
  if (ros2.camera.topic.enabled) live.camera.latency_ns = ros2.camera.topic.clock.latency_ns;
  if (ros2.radar.topic.enabled) live.radar.clock.latency_ns = ros2.radar.topic.clock.latency_ns;
  if (ros2.imu.enabled) live.imu.clock.latency_ns = ros2.imu.clock.latency_ns;
  if (ros2.gps.enabled) live.gps.clock.latency_ns = ros2.gps.clock.latency_ns;
  usvt::ingest_node::LiveReaderWaits waits;
  waits.camera = app.count("--camera-readers") > 0 ? o.camera_readers : 0;
  waits.radar = app.count("--radar-readers") > 0 ? o.radar_readers : 0;
  waits.nav = app.count("--nav-readers") > 0 ? o.nav_readers : 0;
  waits.timeout = wait_timeout(o);
  return usvt::ingest_node::run_live(node, config.live, std::move(*sources), waits, o.quiet);
}

// The command line's replay settings over the file's, checked. Logs the problem and returns false on a bad
// combination.
[[nodiscard]] bool apply_replay_options(const Options& o, usvt::ingest::ReplayConfig& replay) {
  auto& logger = usvt::log::get();
  if (!o.dataset.empty()) replay.dataset_root = o.dataset;
  if (!o.sequence.empty()) replay.sequence = o.sequence;
  if (o.rate > 0.0) replay.clock.rate = o.rate;
  if (o.start_offset >= 0.0) replay.options.start_offset_s = o.start_offset;
  if (o.duration >= 0.0) replay.options.duration_s = o.duration;
  if (o.node.lockstep) replay.clock.mode = usvt::ingest::PacingMode::kLockstep;
  const bool lockstep = replay.clock.mode == usvt::ingest::PacingMode::kLockstep;
  if (lockstep && !o.node.lockstep) {
    logger.error("{}: pacing is lockstep: start the process with --lockstep so every topic uses lockstep QoS",
                 o.node.config);
    return false;
  }
  if (o.wall_epoch_ns > 0 && lockstep) {
    logger.error("--wall-epoch-ns needs real-time pacing");
    return false;
  }
  if (o.loop) replay.options.passes = 0;
  if (o.passes > 0) replay.options.passes = o.passes;
  if (o.flow_window >= 0) replay.flow.window_frames = static_cast<std::uint32_t>(o.flow_window);
  if (replay.dataset_root.empty() || replay.sequence.empty()) {
    logger.error("a dataset root and a sequence are needed (--dataset, --seq or ingest.replay.*)");
    return false;
  }
  return true;
}

int run_replay(usvt::dds::Node& node, const Options& o, usvt::ingest::IngestConfig& config) {
  if (!apply_replay_options(o, config.replay)) return usvt::runtime::kExitUsage;
  usvt::ingest_node::ReplayRunOptions run;
  run.waits = {o.camera_readers, o.radar_readers, o.nav_readers,
               o.eos_readers,    o.info_readers,  wait_timeout(o)};
  run.wall_epoch_ns = o.wall_epoch_ns;
  run.quiet = o.quiet;
  const bool lockstep = config.replay.clock.mode == usvt::ingest::PacingMode::kLockstep;
  return usvt::ingest_node::run_replay(node, config.replay, lockstep, run);
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-ingest")) return 0;
  CLI::App app{"usvt-ingest: dataset replay or live sensors onto DDS"};
  Options options;
  add_options(app, options);
  CLI11_PARSE(app, argc, argv);
  usvt::dds::Node node("ingest", options.node);

  auto config = usvt::ingest::load_ingest_config_file(options.node.config);
  if (!config) {
    usvt::log::get().error("{}", config.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  if (!options.live.mode.empty()) {
    config->mode =
        options.live.mode == "live" ? usvt::ingest::IngestMode::kLive : usvt::ingest::IngestMode::kReplay;
  }
  return config->mode == usvt::ingest::IngestMode::kLive ? run_live(node, app, options, *config)
                                                         : run_replay(node, options, *config);
}
