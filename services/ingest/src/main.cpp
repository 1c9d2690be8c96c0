// usvt-ingest: replays a dataset sequence (USVTrack layout) onto the camera, radar, GPS and IMU topics, in
// timestamp order across sensors, paced in real time or in lockstep (back-pressure, with flow control against
// the tracker's output), then an end-of-sequence; or, in live mode, publishes live sensors (camera, UDP
// radar/IMU datagrams, NMEA GPS) as they arrive.
//
// Looping in lockstep: one continued stream (stamps keep increasing, frame indices repeat per pass) with a
// single end-of-sequence after the last pass. At a pass boundary the next pass's camera frames are held back
// (its radar, GPS and IMU samples go on, which the synchroniser needs to release the last frames) until the
// tracker has published every frame of the pass, so no stage ever joins frames of two passes.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <memory>

#include "flow_control.hpp"
#include "live_node.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/ingest/config.hpp"
#include "writers.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-ingest")) return 0;
  CLI::App app{"usvt-ingest: dataset replay or live sensors onto DDS"};
  usvt::dds::NodeOptions options;
  usvt::dds::add_node_options(app, options);
  std::string dataset, sequence;
  double rate = 0.0, start_offset = -1.0, duration = -1.0, wait_timeout_s = 30.0;
  bool loop = false, quiet = false;
  int flow_window = -1;
  unsigned passes = 0;
  std::int64_t wall_epoch_ns = 0;
  unsigned camera_readers = 2, radar_readers = 1, nav_readers = 1, eos_readers = 1, info_readers = 1;
  app.add_option("--dataset", dataset, "dataset root (overrides ingest.replay.dataset_root)");
  app.add_option("--seq", sequence, "sequence name (overrides ingest.replay.sequence)");
  app.add_option("--rate", rate, "real-time speed factor (overrides ingest.replay.rate)");
  app.add_flag("--loop", loop, "repeat the sequence forever");
  app.add_option("--passes", passes, "replay the sequence this many times (overrides --loop)")
      ->check(CLI::PositiveNumber);
  app.add_option("--flow-window", flow_window,
                 "lockstep: camera frames in flight beyond the tracker's last output, 0: no flow control "
                 "(overrides ingest.replay.flow.window_frames)")
      ->check(CLI::Range(0, static_cast<int>(usvt::ingest::kMaxFlowWindowFrames)));
  app.add_option("--start-offset", start_offset, "skip this much from the first stamp [s]");
  app.add_option("--duration", duration, "replay this much [s]");
  app.add_option("--camera-readers", camera_readers, "wait for this many camera readers before starting")
      ->capture_default_str();
  app.add_option("--radar-readers", radar_readers, "... radar readers")->capture_default_str();
  app.add_option("--nav-readers", nav_readers, "... GPS and IMU readers")->capture_default_str();
  app.add_option("--eos-readers", eos_readers, "... end-of-sequence readers")->capture_default_str();
  app.add_option("--info-readers", info_readers,
                 "lockstep: ... sequence-info readers, which acknowledge it before the first sample")
      ->capture_default_str();
  app.add_option("--wait-timeout", wait_timeout_s, "how long to wait for readers [s]")->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress line on the terminal");
  app.add_option(
      "--wall-epoch-ns", wall_epoch_ns,
      "real time: the replay starts at this wall time [ns since 1970]; started later (e.g. restarted), "
      "it skips what it missed, as a live sensor would");
  LiveOverrides live;
  app.add_option("--mode", live.mode, "replay | live (overrides ingest.mode)")
      ->check(CLI::IsMember({"replay", "live"}));
  app.add_option(
      "--camera-source", live.camera_source,
      "live: V4L2 index or /dev/videoN, GStreamer pipeline, rtsp:// URL or video file (enables it)");
  app.add_option("--radar-port", live.radar_port, "live: UDP port of radar datagrams (enables radar)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--imu-port", live.imu_port, "live: UDP port of IMU datagrams (enables IMU)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--gps-port", live.gps_port, "live: UDP port of NMEA sentences (enables GPS over UDP)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--gps-device", live.gps_device, "live: serial device of the NMEA receiver (enables GPS)");
  app.add_option("--gps-baud", live.gps_baud, "live: serial baud rate")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  usvt::dds::Node node("ingest", options);
  auto& logger = usvt::log::get();

  auto config = usvt::ingest::load_ingest_config_file(options.config);
  if (!config) {
    logger.error("{}", config.status().to_string());
    return 2;
  }
  if (!live.mode.empty()) {
    config->mode = live.mode == "live" ? usvt::ingest::IngestMode::kLive : usvt::ingest::IngestMode::kReplay;
  }
  if (config->mode == usvt::ingest::IngestMode::kLive) {
    apply(live, config->live);
    const auto& l = config->live;
    if (!l.camera_enabled && !l.radar_enabled && !l.imu_enabled && !l.gps_enabled) {
      logger.error("{}: live mode with no source enabled (ingest.live.*.enabled or --camera-source, ...)",
                   options.config);
      return 2;
    }
    auto sources = usvt::ingest::open_live_sources(config->live);
    if (!sources) {
      logger.error("{}", sources.status().to_string());
      return 2;
    }
    if (!node.start().is_ok()) return 3;
    // A live sensor does not wait for consumers, unless reader counts are given on the command line.
    usvt::ingest_node::LiveReaderWaits waits;
    waits.camera = app.count("--camera-readers") > 0 ? camera_readers : 0;
    waits.radar = app.count("--radar-readers") > 0 ? radar_readers : 0;
    waits.nav = app.count("--nav-readers") > 0 ? nav_readers : 0;
    waits.timeout = std::chrono::milliseconds(static_cast<long>(wait_timeout_s * 1000));
    return usvt::ingest_node::run_live(node, config->live, std::move(*sources), waits, quiet);
  }
  auto& replay_config = config->replay;
  if (!dataset.empty()) replay_config.dataset_root = dataset;
  if (!sequence.empty()) replay_config.sequence = sequence;
  if (rate > 0.0) replay_config.clock.rate = rate;
  if (start_offset >= 0.0) replay_config.options.start_offset_s = start_offset;
  if (duration >= 0.0) replay_config.options.duration_s = duration;
  if (options.lockstep) replay_config.clock.mode = usvt::ingest::PacingMode::kLockstep;
  const bool lockstep = replay_config.clock.mode == usvt::ingest::PacingMode::kLockstep;
  if (lockstep && !options.lockstep) {
    logger.error("{}: pacing is lockstep: start the process with --lockstep so every topic uses lockstep QoS",
                 options.config);
    return 2;
  }
  if (wall_epoch_ns > 0 && lockstep) {
    logger.error("--wall-epoch-ns needs real-time pacing");
    return 2;
  }
  if (loop) replay_config.options.passes = 0;
  if (passes > 0) replay_config.options.passes = passes;
  if (flow_window >= 0) replay_config.flow.window_frames = static_cast<std::uint32_t>(flow_window);
  if (replay_config.dataset_root.empty() || replay_config.sequence.empty()) {
    logger.error("a dataset root and a sequence are needed (--dataset, --seq or ingest.replay.*)");
    return 2;
  }
  auto source = usvt::ingest::ReplaySource::open(replay_config.dataset_root, replay_config.sequence,
                                                 replay_config.options);
  if (!source) {
    logger.error("{}", source.status().to_string());
    return 2;
  }
  const auto plan = (*source)->plan();  // a copy: a late start reopens the source
  if (!node.start().is_ok()) return 3;
  auto writers = usvt::ingest_node::make_writers(node);
  if (!writers) {
    logger.error("{}", writers.status().to_string());
    return 3;
  }
  // Flow control: the tracks reader is created with the writers, so the tracker is matched by the time the
  // consumers are.
  std::unique_ptr<usvt::ingest_node::FlowControl> flow;
  if (lockstep && replay_config.flow.window_frames > 0) {
    auto created = usvt::ingest_node::FlowControl::create(node, replay_config.flow, plan.info.name);
    if (!created) {
      logger.error("{}", created.status().to_string());
      return 2;
    }
    flow = std::move(*created);
  } else if (lockstep && replay_config.options.passes != 1) {
    logger.warn("looping in lockstep without flow control: a tracker may join frames of two passes");
  }
  auto& service = node.service();
  usvt::ingest::ReplayClock clock(replay_config.clock);
  auto registration_1 = service.on_user_signal([&] { clock.request_toggle_pause(); });
  auto registration_2 = service.on_stop([&] { (*source)->stop(); });

  const bool has_radar = replay_config.options.streams.radar && plan.radar_files > 0;
  const bool has_gps = replay_config.options.streams.gps && plan.gps_fixes > 0;
  const bool has_imu = replay_config.options.streams.imu && plan.imu_samples > 0;
  usvt_msg_SequenceInfo info{};
  usvt::dds::copy_string(info.sequence_name, plan.info.name);
  info.frame_rate_hz = plan.info.frame_rate_hz;
  info.frame_count = static_cast<uint32_t>(plan.camera_frames);
  info.image_width_px = static_cast<uint32_t>(plan.info.im_width_px);
  info.image_height_px = static_cast<uint32_t>(plan.info.im_height_px);
  info.has_radar = has_radar;
  info.has_gps = has_gps;
  info.has_imu = has_imu;
  info.lockstep = lockstep;
  info.first_stamp_ns = plan.window_start_ns;
  if (auto s = writers->info.write(info); !s.is_ok()) {
    logger.error("{}", s.to_string());
    return 3;
  }

  // Volatile topics: wait for the consumers, or a lockstep replay would start into the void.
  const auto timeout = std::chrono::milliseconds(static_cast<long>(wait_timeout_s * 1000));
  const auto wait = [&](auto& writer, unsigned count, bool needed) {
    if (!needed || count == 0) return true;
    const auto s = writer.wait_for_readers(count, timeout, node.cancel_flag());
    if (!s.is_ok()) logger.error("{}: {}", writer.topic_name(), s.to_string());
    return s.is_ok();
  };
  if (!wait(writers->camera, camera_readers, true) || !wait(writers->radar, radar_readers, has_radar) ||
      !wait(writers->gps, nav_readers, has_gps) || !wait(writers->imu, nav_readers, has_imu) ||
      !wait(writers->eos, eos_readers, true)) {
    return service.stop_requested() ? 0 : 4;
  }
  // The sequence info is latched: a late reader gets it as historical data, which can arrive after the first
  // live samples of the other topics. In lockstep, its readers must hold it before any sample goes out.
  if (lockstep) {
    if (!wait(writers->info, info_readers, true)) return service.stop_requested() ? 0 : 4;
    if (const dds_return_t rc = dds_wait_for_acks(writers->info.handle(), DDS_SECS(10));
        rc != DDS_RETCODE_OK) {
      logger.error("{}: sequence info not acknowledged by its readers: {}", writers->info.topic_name(),
                   dds_strretcode(rc));
      return 4;
    }
  }
  if (wall_epoch_ns > 0) {
    const std::int64_t now = usvt::runtime::wall_time_ns();
    if (now < wall_epoch_ns) {
      if (service.wait_for_stop(std::chrono::milliseconds((wall_epoch_ns - now) / 1000000))) return 0;
    } else {
      const double missed_s = static_cast<double>(now - wall_epoch_ns) * 1e-9 * replay_config.clock.rate;
      auto options_now = replay_config.options;
      options_now.start_offset_s += missed_s;
      auto reopened =
          usvt::ingest::ReplaySource::open(replay_config.dataset_root, replay_config.sequence, options_now);
      if (!reopened) {
        logger.error("{}", reopened.status().to_string());
        return 2;
      }
      source = std::move(reopened);
      logger.warn("started {:.2f} s after the replay's wall-clock start: skipping what was missed", missed_s);
      node.health().set("skipped_ms_at_start", static_cast<std::uint64_t>(missed_s * 1000));
    }
  }
  service.ready("replaying " + plan.info.name + (lockstep ? " (lockstep)" : ""));
  logger.info("replaying {}: {} camera frames, {} radar scans, {} GPS fixes, {} IMU samples ({})",
              plan.info.name, plan.camera_frames, plan.radar_files, plan.gps_fixes, plan.imu_samples,
              lockstep ? "lockstep" : "real time x" + std::to_string(replay_config.clock.rate));

  usvt::ingest::Pacer pacer(clock);
  usvt::ingest::ProgressMeter meter(
      replay_config.options.passes == 0 ? 0 : plan.camera_frames * replay_config.options.passes);
  std::uint64_t seq_camera = 0, seq_radar = 0, seq_gps = 0, seq_imu = 0, seq_eos = 0;
  std::int64_t last_progress_ns = 0;
  usvt::dds::RadarScanMessage radar_message;
  int rc = 0;
  // The source stamp is taken after the flow-control wait: latency figures start when the frame goes out.
  const auto publish_camera = [&](const usvt::CameraFrame& frame) {
    if (flow) flow->await_room();
    usvt_msg_CameraImage msg;
    usvt::dds::to_message(frame, {++seq_camera, usvt::runtime::wall_time_ns()}, msg);
    auto status = writers->camera.write(msg, node.cancel_flag());
    node.health().add_processed();
    if (flow && status.is_ok()) {
      flow->published(frame.stamp_ns);
      flow->report();
    }
    return status;
  };
  // Lockstep loop: camera frames of a new pass waiting for the tracker to finish the previous one.
  std::deque<usvt::CameraFrame> held;
  bool holding = false;
  const auto release_held = [&](bool wait_for_tracker) {
    if (wait_for_tracker) flow->await(0);
    holding = false;
    usvt::Status status;
    while (!held.empty() && status.is_ok()) {
      status = publish_camera(held.front());
      held.pop_front();
    }
    return status;
  };
  while (auto event = (*source)->next()) {
    service.heartbeat();
    const std::int64_t stamp = usvt::ingest::stamp_of(*event);
    if (!lockstep && !pacer.wait_until_due(stamp, *node.cancel_flag())) break;
    const usvt::dds::Stamping stamping{0, usvt::runtime::wall_time_ns()};
    usvt::Status status;
    if (holding) {
      flow->poll();
      if (flow->in_flight() == 0 || !flow->tracker_matched()) status = release_held(false);
    }
    if (auto* frame = std::get_if<usvt::CameraFrame>(&*event)) {
      if (holding) {
        held.push_back(std::move(*frame));
        // A full hold: the tracker must finish the pass before more of the next one is read.
        if (held.size() >= flow->window_frames()) status = release_held(true);
      } else if (status.is_ok()) {
        status = publish_camera(*frame);
      }
    } else if (auto* scan = std::get_if<usvt::RadarScan>(&*event)) {
      usvt::dds::to_message(*scan, {++seq_radar, stamping.source_stamp_ns}, radar_message);
      status = writers->radar.write(radar_message.msg, node.cancel_flag());
    } else if (auto* fix = std::get_if<usvt::GpsFix>(&*event)) {
      usvt_msg_GpsFix msg;
      usvt::dds::to_message(*fix, plan.info.name, {++seq_gps, stamping.source_stamp_ns}, msg);
      status = writers->gps.write(msg, node.cancel_flag());
    } else if (auto* imu = std::get_if<usvt::ImuSample>(&*event)) {
      usvt_msg_ImuSample msg;
      usvt::dds::to_message(*imu, plan.info.name, {++seq_imu, stamping.source_stamp_ns}, msg);
      status = writers->imu.write(msg, node.cancel_flag());
    } else if (auto* end = std::get_if<usvt::ingest::EndOfSequence>(&*event);
               end != nullptr && lockstep && !end->final) {
      // One continued stream in lockstep: downstream sees a single end-of-sequence, after the last pass.
      holding = flow != nullptr && flow->tracker_matched();
    } else if (end != nullptr) {
      if (holding && status.is_ok()) status = release_held(true);
      usvt_msg_EndOfSequence msg{};
      usvt::dds::copy_string(msg.sequence_name, end->sequence);
      msg.last_frame = end->last_frame;
      msg.camera_frames = seq_camera;
      msg.radar_scans = seq_radar;
      msg.gps_fixes = seq_gps;
      msg.imu_samples = seq_imu;
      msg.stamp_ns = end->stamp_ns;
      ++seq_eos;
      if (status.is_ok()) status = writers->eos.write(msg, node.cancel_flag());
    }
    if (!status.is_ok()) {
      if (status.code() == usvt::StatusCode::kCancelled) break;
      logger.error("{}", status.to_string());
      node.health().add_error();
    }
    const std::int64_t now = usvt::runtime::monotonic_ns();
    if (replay_config.progress_interval_s > 0 &&
        now - last_progress_ns > replay_config.progress_interval_s * 1e9) {
      last_progress_ns = now;
      const auto progress = meter.update(seq_camera, stamp - plan.window_start_ns, clock.paused(), now);
      if (!quiet) std::fprintf(stderr, "\r%s", usvt::ingest::format_progress(progress).c_str());
      service.status(usvt::ingest::format_progress(progress));
    }
  }
  if (!quiet) std::fprintf(stderr, "\n");
  const auto counters = (*source)->counters();
  node.health().set("camera_frames", counters.camera_frames);
  node.health().set("radar_scans", counters.radar_scans);
  node.health().set("missing_files", counters.missing_files);
  node.health().set("corrupt_images", counters.corrupt_images);
  node.health().set("bad_rows", counters.bad_rows);
  if (flow) {
    flow->poll();
    flow->report();
    logger.info("flow control: {}", flow->summary());
  }
  // Let reliable readers fetch everything before the writers go away: at most 10 s in all at the end of the
  // replay, 1 s when stopped (a killed reader stays matched until its lease expires and never acknowledges).
  const std::int64_t acks_deadline_ns =
      usvt::runtime::monotonic_ns() + (service.stop_requested() ? 1'000'000'000LL : 10'000'000'000LL);
  for (dds_entity_t w : {writers->camera.handle(), writers->radar.handle(), writers->gps.handle(),
                         writers->imu.handle(), writers->eos.handle()}) {
    (void)dds_wait_for_acks(w, std::max<std::int64_t>(0, acks_deadline_ns - usvt::runtime::monotonic_ns()));
  }
  logger.info(
      "published {} camera frames, {} radar scans, {} GPS fixes, {} IMU samples; skipped: {} missing, {} "
      "corrupt images, {} bad rows",
      seq_camera, seq_radar, seq_gps, seq_imu, counters.missing_files, counters.corrupt_images,
      counters.bad_rows);
  return rc;
}
