#include "replay_node.hpp"

#include <algorithm>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "flow_control.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/ingest/replay_clock.hpp"
#include "usvt/ingest/replay_source.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "writers.hpp"

namespace usvt::ingest_node {

namespace {

using SourceResult = Expected<std::unique_ptr<ingest::ReplaySource>>;

// The streams the replay has samples of (selected and present in the sequence).
struct Streams {
  bool radar = false, gps = false, imu = false;
};

Streams present_streams(const ingest::ReplayConfig& config, const ingest::ReplayPlan& plan) {
  return {config.options.streams.radar && plan.radar_files > 0,
          config.options.streams.gps && plan.gps_fixes > 0,
          config.options.streams.imu && plan.imu_samples > 0};
}

usvt_msg_SequenceInfo sequence_info(const ingest::ReplayPlan& plan, const Streams& streams, bool lockstep) {
  usvt_msg_SequenceInfo info{};
  dds::copy_string(info.sequence_name, plan.info.name);
  info.frame_rate_hz = plan.info.frame_rate_hz;
  info.frame_count = static_cast<uint32_t>(plan.camera_frames);
  info.image_width_px = static_cast<uint32_t>(plan.info.im_width_px);
  info.image_height_px = static_cast<uint32_t>(plan.info.im_height_px);
  info.has_radar = streams.radar;
  info.has_gps = streams.gps;
  info.has_imu = streams.imu;
  info.lockstep = lockstep;
  info.first_stamp_ns = plan.window_start_ns;
  return info;
}

// Flow control: the tracks reader is created with the writers, so the tracker is matched by the time the
// consumers are. Null without lockstep or with a zero window.
[[nodiscard]] bool create_flow_control(dds::Node& node, const ingest::ReplayConfig& config, bool lockstep,
                                       const std::string& sequence, std::unique_ptr<FlowControl>& flow) {
  if (lockstep && config.flow.window_frames > 0) {
    auto created = FlowControl::create(node, config.flow, sequence);
    if (!created) {
      log::get().error("{}", created.status().to_string());
      return false;
    }
    flow = std::move(*created);
  } else if (lockstep && config.options.passes != 1) {
    log::get().warn("looping in lockstep without flow control: a tracker may join frames of two passes");
  }
  return true;
}

// Volatile topics: wait for the consumers, or a lockstep replay would start into the void. The sequence info
// is latched: a late reader gets it as historical data, which can arrive after the first live samples of the
// other topics. In lockstep, its readers must hold it before any sample goes out. An exit code when the
// replay must not start.
std::optional<int> wait_for_consumers(dds::Node& node, Writers& writers, const ReplayReaderWaits& waits,
                                      const Streams& streams, bool lockstep) {
  auto& logger = log::get();
  const auto wait = [&](auto& writer, unsigned count, bool needed) {
    if (!needed || count == 0) return true;
    const auto s = writer.wait_for_readers(count, waits.timeout, node.cancel_flag());
    if (!s.is_ok()) logger.error("{}: {}", writer.topic_name(), s.to_string());
    return s.is_ok();
  };
  if (!wait(writers.camera, waits.camera, true) || !wait(writers.radar, waits.radar, streams.radar) ||
      !wait(writers.gps, waits.nav, streams.gps) || !wait(writers.imu, waits.nav, streams.imu) ||
      !wait(writers.eos, waits.eos, true)) {
    return node.service().stop_requested() ? usvt::runtime::kExitOk : usvt::runtime::kExitDdsFailure;
  }
  if (!lockstep) return std::nullopt;
  if (!wait(writers.info, waits.info, true))
    return node.service().stop_requested() ? usvt::runtime::kExitOk : usvt::runtime::kExitDdsFailure;
  if (const dds_return_t rc = dds_wait_for_acks(writers.info.handle(), DDS_SECS(10)); rc != DDS_RETCODE_OK) {
    logger.error("{}: sequence info not acknowledged by its readers: {}", writers.info.topic_name(),
                 dds_strretcode(rc));
    return usvt::runtime::kExitDdsFailure;
  }
  return std::nullopt;
}

// --wall-epoch-ns: waits for the replay's wall-clock start, or, started later (e.g. restarted), reopens the
// source past what was missed, as a live sensor would. An exit code when the replay must not start.
std::optional<int> start_at_wall_epoch(dds::Node& node, const ingest::ReplayConfig& config,
                                       std::int64_t wall_epoch_ns, SourceResult& source) {
  const std::int64_t now = runtime::wall_time_ns();
  if (now < wall_epoch_ns) {
    if (node.service().wait_for_stop(std::chrono::milliseconds((wall_epoch_ns - now) / 1000000))) return 0;
    return std::nullopt;
  }
  const double missed_s = static_cast<double>(now - wall_epoch_ns) * 1e-9 * config.clock.rate;
  auto options_now = config.options;
  options_now.start_offset_s += missed_s;
  auto reopened = ingest::ReplaySource::open(config.dataset_root, config.sequence, options_now);
  if (!reopened) {
    log::get().error("{}", reopened.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  source = std::move(reopened);
  log::get().warn("started {:.2f} s after the replay's wall-clock start: skipping what was missed", missed_s);
  node.health().set("skipped_ms_at_start", static_cast<std::uint64_t>(missed_s * 1000));
  return std::nullopt;
}

// The replay loop: each event of the source onto its topic, the lockstep hold at pass boundaries, the
// progress line.
class ReplayLoop {
 public:
  ReplayLoop(dds::Node& node, const ingest::ReplayConfig& config, const ingest::ReplayPlan& plan,
             bool lockstep, Writers& writers, FlowControl* flow, ingest::ReplayClock& clock)
      : node_(node),
        config_(config),
        plan_(plan),
        lockstep_(lockstep),
        writers_(writers),
        flow_(flow),
        clock_(clock),
        pacer_(clock),
        meter_(config.options.passes == 0 ? 0 : plan.camera_frames * config.options.passes) {}

  void run(ingest::ReplaySource& source, bool quiet) {
    while (auto event = source.next()) {
      node_.service().heartbeat();
      const std::int64_t stamp = ingest::stamp_of(*event);
      if (!lockstep_ && !pacer_.wait_until_due(stamp, *node_.cancel_flag())) break;
      const Status status = publish(*event);
      if (!status.is_ok()) {
        if (status.code() == StatusCode::kCancelled) break;
        log::get().error("{}", status.to_string());
        node_.health().add_error();
      }
      report_progress(stamp, quiet);
    }
    if (!quiet) std::fprintf(stderr, "\n");
  }

  void log_published(const ingest::ReplayCounters& counters) const {
    log::get().info(
        "published {} camera frames, {} radar scans, {} GPS fixes, {} IMU samples; skipped: {} missing, {} "
        "corrupt images, {} bad rows",
        seq_camera_, seq_radar_, seq_gps_, seq_imu_, counters.missing_files, counters.corrupt_images,
        counters.bad_rows);
  }

 private:
  // One event onto its topic; camera frames of a new pass held back while the tracker finishes the last one.
  Status publish(ingest::ReplayEvent& event) {
    const dds::Stamping stamping{0, runtime::wall_time_ns()};
    Status status;
    if (holding_) {
      flow_->poll();
      if (flow_->in_flight() == 0 || !flow_->tracker_matched()) status = release_held(false);
    }
    if (auto* frame = std::get_if<CameraFrame>(&event)) {
      if (holding_) {
        held_.push_back(std::move(*frame));
        // A full hold: the tracker must finish the pass before more of the next one is read.
        if (held_.size() >= flow_->window_frames()) status = release_held(true);
      } else if (status.is_ok()) {
        status = publish_camera(*frame);
      }
    } else if (auto* scan = std::get_if<RadarScan>(&event)) {
      dds::to_message(*scan, {++seq_radar_, stamping.source_stamp_ns}, radar_message_);
      status = writers_.radar.write(radar_message_.msg, node_.cancel_flag());
    } else if (auto* fix = std::get_if<GpsFix>(&event)) {
      usvt_msg_GpsFix msg;
      dds::to_message(*fix, plan_.info.name, {++seq_gps_, stamping.source_stamp_ns}, msg);
      status = writers_.gps.write(msg, node_.cancel_flag());
    } else if (auto* imu = std::get_if<ImuSample>(&event)) {
      usvt_msg_ImuSample msg;
      dds::to_message(*imu, plan_.info.name, {++seq_imu_, stamping.source_stamp_ns}, msg);
      status = writers_.imu.write(msg, node_.cancel_flag());
    } else if (auto* end = std::get_if<ingest::EndOfSequence>(&event);
               end != nullptr && lockstep_ && !end->final) {
      // One continued stream in lockstep: downstream sees a single end-of-sequence, after the last pass.
      holding_ = flow_ != nullptr && flow_->tracker_matched();
    } else if (end != nullptr) {
      if (holding_ && status.is_ok()) status = release_held(true);
      if (status.is_ok()) status = publish_end(*end);
    }
    return status;
  }

  // The source stamp is taken after the flow-control wait: latency figures start when the frame goes out.
  Status publish_camera(const CameraFrame& frame) {
    if (flow_) flow_->await_room();
    usvt_msg_CameraImage msg;
    dds::to_message(frame, {++seq_camera_, runtime::wall_time_ns()}, msg);
    auto status = writers_.camera.write(msg, node_.cancel_flag());
    node_.health().add_processed();
    if (flow_ && status.is_ok()) {
      flow_->published(frame.stamp_ns);
      flow_->report();
    }
    return status;
  }

  // The held camera frames, after the tracker finished the previous pass when `wait_for_tracker`.
  Status release_held(bool wait_for_tracker) {
    if (wait_for_tracker) flow_->await(0);
    holding_ = false;
    Status status;
    while (!held_.empty() && status.is_ok()) {
      status = publish_camera(held_.front());
      held_.pop_front();
    }
    return status;
  }

  Status publish_end(const ingest::EndOfSequence& end) {
    usvt_msg_EndOfSequence msg{};
    dds::copy_string(msg.sequence_name, end.sequence);
    msg.last_frame = end.last_frame;
    msg.camera_frames = seq_camera_;
    msg.radar_scans = seq_radar_;
    msg.gps_fixes = seq_gps_;
    msg.imu_samples = seq_imu_;
    msg.stamp_ns = end.stamp_ns;
    return writers_.eos.write(msg, node_.cancel_flag());
  }

  void report_progress(std::int64_t stamp, bool quiet) {
    const std::int64_t now = runtime::monotonic_ns();
    if (config_.progress_interval_s > 0 && now - last_progress_ns_ > config_.progress_interval_s * 1e9) {
      last_progress_ns_ = now;
      const auto progress = meter_.update(seq_camera_, stamp - plan_.window_start_ns, clock_.paused(), now);
      if (!quiet) std::fprintf(stderr, "\r%s", ingest::format_progress(progress).c_str());
      node_.service().status(ingest::format_progress(progress));
    }
  }

  dds::Node& node_;
  const ingest::ReplayConfig& config_;
  const ingest::ReplayPlan& plan_;
  const bool lockstep_;
  Writers& writers_;
  FlowControl* flow_;  // null: no flow control
  ingest::ReplayClock& clock_;
  ingest::Pacer pacer_;
  ingest::ProgressMeter meter_;
  std::uint64_t seq_camera_ = 0, seq_radar_ = 0, seq_gps_ = 0, seq_imu_ = 0;
  std::int64_t last_progress_ns_ = 0;
  dds::RadarScanMessage radar_message_;
  std::deque<CameraFrame> held_;  // lockstep loop: camera frames of a new pass
  bool holding_ = false;
};

// The source's counters into health, the flow-control summary, and the writers' acknowledgements: at most
// 10 s in all at the end of the replay, 1 s when stopped (a killed reader stays matched until its lease
// expires and never acknowledges).
void finish(dds::Node& node, const ingest::ReplayCounters& counters, FlowControl* flow,
            const Writers& writers) {
  node.health().set("camera_frames", counters.camera_frames);
  node.health().set("radar_scans", counters.radar_scans);
  node.health().set("missing_files", counters.missing_files);
  node.health().set("corrupt_images", counters.corrupt_images);
  node.health().set("bad_rows", counters.bad_rows);
  if (flow) {
    flow->poll();
    flow->report();
    log::get().info("flow control: {}", flow->summary());
  }
  const std::int64_t acks_deadline_ns =
      runtime::monotonic_ns() + (node.service().stop_requested() ? 1'000'000'000LL : 10'000'000'000LL);
  for (dds_entity_t w : {writers.camera.handle(), writers.radar.handle(), writers.gps.handle(),
                         writers.imu.handle(), writers.eos.handle()}) {
    (void)dds_wait_for_acks(w, std::max<std::int64_t>(0, acks_deadline_ns - runtime::monotonic_ns()));
  }
}

}  // namespace

int run_replay(dds::Node& node, const ingest::ReplayConfig& config, bool lockstep,
               const ReplayRunOptions& options) {
  auto& logger = log::get();
  SourceResult source = ingest::ReplaySource::open(config.dataset_root, config.sequence, config.options);
  if (!source) {
    logger.error("{}", source.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  const auto plan = (*source)->plan();  // a copy: a late start reopens the source
  if (!node.start().is_ok()) return usvt::runtime::kExitDdsSetup;
  auto writers = make_writers(node);
  if (!writers) {
    logger.error("{}", writers.status().to_string());
    return usvt::runtime::kExitDdsSetup;
  }
  std::unique_ptr<FlowControl> flow;
  if (!create_flow_control(node, config, lockstep, plan.info.name, flow)) return usvt::runtime::kExitUsage;
  auto& service = node.service();
  ingest::ReplayClock clock(config.clock);
  auto registration_1 = service.on_user_signal([&] { clock.request_toggle_pause(); });
  auto registration_2 = service.on_stop([&] { (*source)->stop(); });

  const Streams streams = present_streams(config, plan);
  if (auto s = writers->info.write(sequence_info(plan, streams, lockstep)); !s.is_ok()) {
    logger.error("{}", s.to_string());
    return usvt::runtime::kExitDdsSetup;
  }
  if (auto rc = wait_for_consumers(node, *writers, options.waits, streams, lockstep)) return *rc;
  if (options.wall_epoch_ns > 0) {
    if (auto rc = start_at_wall_epoch(node, config, options.wall_epoch_ns, source)) return *rc;
  }
  service.ready("replaying " + plan.info.name + (lockstep ? " (lockstep)" : ""));
  logger.info("replaying {}: {} camera frames, {} radar scans, {} GPS fixes, {} IMU samples ({})",
              plan.info.name, plan.camera_frames, plan.radar_files, plan.gps_fixes, plan.imu_samples,
              lockstep ? "lockstep" : "real time x" + std::to_string(config.clock.rate));

  ReplayLoop loop(node, config, plan, lockstep, *writers, flow.get(), clock);
  loop.run(**source, options.quiet);
  const auto counters = (*source)->counters();
  finish(node, counters, flow.get(), *writers);
  loop.log_published(counters);
  return 0;
}

}  // namespace usvt::ingest_node
