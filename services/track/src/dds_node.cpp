// usvt-track as a DDS process: the samples are converted to plain types and joined per camera frame by
// FrameJoin (usvt/track/frame_join.hpp: detections, clusters and ego pose; camera-only after
// --join-timeout-ms in live mode, exact in lockstep mode); each joined frame is tracked, written to the
// tracks file and published.
#include "dds_node.hpp"

#include "frame_order.hpp"
#include "persistence.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/entry_time.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"
#include "usvt/dds/stage_loop.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/track/cmc.hpp"
#include "usvt/track/frame_join.hpp"
#include "usvt/track/tracker.hpp"

namespace usvt::track {

namespace {

using dds::make_input;
using dds::take_all;

// Percentiles over the last kWindow latencies (the stage health keeps the camera-to-tracks figure).
class LatencyWindow {
 public:
  void record(std::int64_t latency_ns) {
    if (values_.size() < kWindow) {
      values_.push_back(latency_ns);
    } else {
      values_[next_] = latency_ns;
    }
    next_ = (next_ + 1) % kWindow;
  }
  [[nodiscard]] std::uint64_t percentile_us(double q) const {
    if (values_.empty()) return 0;
    std::vector<std::int64_t> sorted = values_;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    return static_cast<std::uint64_t>(std::max<std::int64_t>(0, sorted[k]) / 1000);
  }

 private:
  static constexpr std::size_t kWindow = 4096;
  std::vector<std::int64_t> values_;
  std::size_t next_ = 0;
};

struct TrackOptions {
  std::string out_path, tracker_name, rcm = "config", state_file, run_id;
  bool no_radar = false, exit_after_sequence = false;
  int join_timeout_ms = 500, snapshot_every = 30, eos_grace_ms = 2000;
};

void add_track_options(CLI::App& app, TrackOptions& o) {
  app.add_option("--out", o.out_path,
                 "also write MOT rows (frame,id,x,y,w,h,score,class,-1,-1) to this file");
  app.add_option("--tracker", o.tracker_name, "override track.tracker");
  app.add_option("--rcm", o.rcm, "off, on (the paper's RCM), fusion (RCM + docs/fusion.md) or config")
      ->capture_default_str();
  app.add_flag("--no-radar", o.no_radar, "camera only: do not subscribe to radar clusters");
  app.add_option("--join-timeout-ms", o.join_timeout_ms, "live mode: longest wait for a frame's clusters")
      ->capture_default_str();
  app.add_option("--snapshot-every", o.snapshot_every,
                 "publish the restart snapshot every N frames (0: never)")
      ->capture_default_str();
  app.add_option("--state-file", o.state_file,
                 "also keep the snapshot in this file and resume from it at start (then append to --out)");
  app.add_option("--run-id", o.run_id,
                 "resume from --state-file only if it was written with this run id (usvt-launch: {run_id})");
  app.add_flag("--exit-after-sequence", o.exit_after_sequence, "exit once a replayed sequence is complete");
  app.add_option("--eos-grace-ms", o.eos_grace_ms,
                 "live mode: after the end-of-sequence marker, frames still missing are given up after this "
                 "long without input")
      ->capture_default_str();
}

// track.* with the --tracker and --rcm overrides; the failure logged (kExitUsage).
std::optional<TrackerConfig> load_config(const std::string& path, const TrackOptions& o) {
  auto& logger = log::get();
  auto loaded =
      dds::load_stage_config(path, [](config::ConfigReader& r) { return load_tracker_config(r, "track"); });
  if (!loaded) {
    logger.error("{}", loaded.status().to_string());
    return std::nullopt;
  }
  TrackerConfig config = std::move(*loaded);
  if (!o.tracker_name.empty()) {
    const auto kind = tracker_kind_from_string(o.tracker_name);
    if (!kind) {
      logger.error("--tracker: unknown tracker '{}'", o.tracker_name);
      return std::nullopt;
    }
    config.kind = *kind;
  }
  if (!apply_rcm_mode(config, o.rcm)) {
    logger.error("--rcm: expected off, on, fusion or config, got '{}'", o.rcm);
    return std::nullopt;
  }
  return config;
}

struct Endpoints {
  dds::Input<usvt_msg_Detections2D> detections;
  dds::Input<usvt_msg_RadarClusters> clusters;
  dds::Input<usvt_msg_EndOfSequence> eos;
  // The ego pose of each frame (track.cmc.mode imu / image_then_imu: its attitude; fusion: the tracks'
  // world-frame state) comes with the clusters; only with --no-radar from the synced frames. The camera
  // calibration (IMU camera motion) comes from sync. Empty when not needed.
  std::optional<dds::Input<usvt_msg_SyncedFrame>> synced;
  std::optional<dds::Input<usvt_msg_Calibration>> calibration;
  dds::Output<usvt_msg_TrackList> tracks;
  dds::Output<usvt_msg_TrackerSnapshot> state;  // latched
};

Expected<Endpoints> make_endpoints(const dds::Node& node, bool need_pose, bool radar) {
  const auto& p = node.participant();
  const auto data_qos = node.data_qos(dds::QosProfile::kReliable);
  auto detections = make_input<usvt_msg_Detections2D>(p, dds::topics::kDetections, data_qos);
  auto clusters = make_input<usvt_msg_RadarClusters>(p, dds::topics::kClusters, data_qos);
  auto eos = make_input<usvt_msg_EndOfSequence>(p, dds::topics::kEndOfSequence, data_qos);
  std::optional<dds::Input<usvt_msg_SyncedFrame>> synced;
  std::optional<dds::Input<usvt_msg_Calibration>> calibration;
  if (need_pose && !radar) {
    auto s = make_input<usvt_msg_SyncedFrame>(p, dds::topics::kSyncedFrame, data_qos, 64);
    if (!s) return s.status();
    synced.emplace(std::move(*s));
  }
  if (need_pose) {
    auto c = make_input<usvt_msg_Calibration>(p, dds::topics::kCalibration, dds::QosProfile::kLatched, 1);
    if (!c) return c.status();
    calibration.emplace(std::move(*c));
  }
  // A deep history: on a lossy link, repairs of a reliable keep-last topic need the sample still there.
  constexpr int kTracksHistory = 64;
  auto tracks = dds::make_output<usvt_msg_TrackList>(p, dds::topics::kTracks, data_qos, kTracksHistory);
  auto state =
      dds::make_output<usvt_msg_TrackerSnapshot>(p, dds::topics::kTrackerSnapshot, dds::QosProfile::kLatched);
  if (auto st = dds::first_error(detections, clusters, eos, tracks, state); !st.is_ok()) return st;
  return Endpoints{std::move(*detections), std::move(*clusters), std::move(*eos),  std::move(synced),
                   std::move(calibration), std::move(*tracks),   std::move(*state)};
}

// Attach ids 1-3: detections, clusters, end of sequence; then, when there, calibration and synced frames.
Status attach(dds::StageLoop& loop, const Endpoints& io) {
  std::vector<dds_entity_t> readers{io.detections.reader.handle(), io.clusters.reader.handle(),
                                    io.eos.reader.handle()};
  if (io.calibration) readers.push_back(io.calibration->reader.handle());
  if (io.synced) readers.push_back(io.synced->reader.handle());
  for (const dds_entity_t r : readers) {
    if (auto s = loop.attach(r); !s.is_ok()) return s;
  }
  return Status::ok();
}

// The stage's work in each loop pass: the samples into the FrameJoin, each frame it releases tracked,
// persisted and published, the end of a sequence reported.
class TrackStage {
 public:
  // Whether a lockstep sequence ended without all its announced frames (the exit code then says so).
  [[nodiscard]] bool frames_lost() const { return frames_lost_; }

  TrackStage(dds::Node& node, Endpoints& io, const TrackOptions& options, const TrackerConfig& config,
             Tracker& tracker, Persistence& persistence, CameraMotionSelector& cmc)
      : node_(node),
        io_(io),
        options_(options),
        config_(config),
        tracker_(tracker),
        persistence_(persistence),
        cmc_(cmc),
        need_pose_(io.calibration.has_value()),
        kind_name_(to_string(config.kind)),
        join_(join_options(options, need_pose_, node.options().lockstep), runtime::monotonic_ns()) {
    // Frames going backwards within a sequence (a restarted replay from frame 1) are refused and counted.
    if (persistence_.resumed()) {
      frame_order_.resume(persistence_.resumed_sequence(), persistence_.resumed_frame(),
                          persistence_.resumed_stamp_ns());
    }
  }

  [[nodiscard]] std::string ready_status() const {
    return "tracking with " + std::string(kind_name_) +
           (config_.fusion.enabled ? " + fusion"
            : config_.rcm.enabled  ? " + RCM"
                                   : "");
  }

  dds::Pass pass(const dds::StageLoop::Triggered& triggered) {
    const std::int64_t now = runtime::monotonic_ns();
    if (!triggered.empty()) join_.input_arrived(now);
    take_inputs(now);
    release_frames(now);
    return finish_sequence(now);
  }

  // After a stop: what is queued for the tracks file written and synced.
  void stopped() {
    persistence_.sync(runtime::monotonic_ns());
    log::get().info("stopping after {} frames", join_.counters().frames_released);
  }

 private:
  static FrameJoinOptions join_options(const TrackOptions& o, bool need_pose, bool lockstep) {
    FrameJoinOptions j;
    j.radar = !o.no_radar;
    j.need_pose = need_pose;
    j.lockstep = lockstep;
    j.join_timeout_ns = o.join_timeout_ms * 1'000'000LL;
    j.eos_grace_ns = o.eos_grace_ms * 1'000'000LL;
    return j;
  }

  void take_inputs(std::int64_t now) {
    auto& health = node_.health();
    for (auto& s : take_all(io_.detections, health)) {
      health.record_received(dds::topics::kDetections, s->header.seq);
      if (sequence_ != s->header.sequence_name) sequence_ = s->header.sequence_name;
      join_.add_detections(dds::from_message(s.get()),
                           detections_entry_.of(io_.detections.reader, s, s->header.source_stamp_ns), now);
    }
    for (auto& s : take_all(io_.clusters, health)) {
      health.record_received(dds::topics::kClusters, s->header.seq);
      if (need_pose_) join_.add_pose(s->header.frame, dds::from_message(s->ego));
      join_.add_clusters(dds::from_message(s.get()),
                         clusters_entry_.of(io_.clusters.reader, s, s->header.source_stamp_ns));
    }
    for (auto& s : take_all(io_.eos, health)) {
      join_.end_of_sequence({s->sequence_name, s->last_frame, s->camera_frames});
      frame_order_.end_of_sequence(s->sequence_name);
    }
    if (need_pose_) take_poses();
  }

  void take_poses() {
    auto& health = node_.health();
    if (io_.synced) {
      for (auto& s : take_all(*io_.synced, health)) {
        health.record_received(dds::topics::kSyncedFrame, s->header.seq);
        join_.add_pose(s->header.frame, dds::from_message(s->ego));
      }
    }
    for (auto& s : take_all(*io_.calibration, health)) {
      if (auto st = cmc_.set_camera(dds::from_message(s.get())); !st.is_ok()) {
        log::get().error("{}", st.to_string());
        health.add_error();
      } else {
        log::get().info("camera motion ({}): calibration revision {} from {}", to_string(config_.cmc.mode),
                        s->revision, s->source);
      }
    }
  }

  // Every step FrameJoin has now; ends early when a stop interrupts a blocked write.
  void release_frames(std::int64_t now) {
    const auto accepts = [this](const FrameDetections& d) {
      return frame_order_.accepts(d.sequence, d.frame, d.stamp_ns);
    };
    for (;;) {
      auto step = join_.next(now, accepts);
      if (!step) return;
      switch (step->kind) {
        case JoinStep::Kind::kRefused:
          refuse_backwards(step->frame.detections.sequence, step->frame.detections.frame);
          break;
        case JoinStep::Kind::kClustersWithoutDetections:
          node_.health().add("clusters_without_detections");
          break;
        case JoinStep::Kind::kTrack:
          if (step->camera_only) node_.health().add("camera_only_frames");
          if (!track_frame(std::move(step->frame), step->camera_only)) return;
          break;
      }
    }
  }

  void refuse_backwards(const std::string& name, std::uint32_t frame) {
    node_.health().add("frames_backwards");
    const std::uint64_t refused = join_.counters().frames_refused;
    if (worth_logging(refused)) {
      log::get().warn("{}: frame {} after frame {}: refused, frames go backwards ({} refused so far)", name,
                      frame, frame_order_.newest(), refused);
    }
  }

  // `camera_only`: radar is on but the frame's clusters did not come. False: a stop interrupted the write.
  bool track_frame(JoinedFrame&& frame, bool camera_only) {
    frame_order_.tracked(frame.detections.sequence, frame.detections.frame, frame.detections.stamp_ns);
    FrameInput input = tracker_input(frame);
    const auto outputs = tracker_.update(input);
    rows_.clear();
    for (const auto& t : outputs) {
      if (options_.out_path.empty()) break;  // rows are kept only for the tracks file
      rows_.push_back(dataset::track_row(input.frame, t));
    }
    const std::uint64_t frames_done = join_.counters().frames_released;
    // Before publishing: an id others saw is never handed out again, and the rows are on disk first.
    const auto every = static_cast<std::uint64_t>(options_.snapshot_every);
    save_snapshot(input.frame, input.stamp_ns, options_.snapshot_every > 0 && frames_done % every == 0);
    persistence_.append(rows_, runtime::monotonic_ns());
    dds::TrackListMessage message;
    dds::to_message(outputs, frame.detections.sequence, input.frame, input.stamp_ns, kind_name_,
                    config_.rcm.enabled, camera_only, {++seq_, frame.source_stamp_ns}, message);
    if (dds::write_output(node_, io_.tracks.writer, message.msg) == dds::WriteResult::kCancelled)
      return false;
    record_latencies(frame, frames_done);
    return true;
  }

  // The tracker's input for `frame`: its detections, its camera motion, its clusters and ego pose.
  FrameInput tracker_input(JoinedFrame& frame) {
    FrameInput input;
    input.frame = frame.detections.frame;
    input.stamp_ns = frame.detections.stamp_ns;
    input.detections = std::move(frame.detections.detections);
    if (input.frame <= last_motion_frame_)
      cmc_.reset();  // a new sequence (or a replay): no previous attitude
    last_motion_frame_ = input.frame;
    input.motion = cmc_.select(frame.detections.motion, frame.pose ? &*frame.pose : nullptr);
    if (frame.pose) input.ego = *frame.pose;
    if (need_pose_) publish_cmc_health();
    if (frame.clusters && !frame.clusters->radar_less) {
      input.radar_available = true;
      input.clusters = std::move(frame.clusters->clusters);
    }
    return input;
  }

  void publish_cmc_health() {
    auto& health = node_.health();
    const CmcCounters& c = cmc_.counters();
    health.set("cmc_image_frames", c.image_used);
    health.set("cmc_imu_frames", c.imu_used);
    health.set("cmc_imu_fallback_frames", c.imu_fallback);
    health.set("cmc_uncompensated_frames", c.no_compensation);
    health.set("cmc_imu_unavailable_frames", c.imu_unavailable);
    health.set("cmc_imu_rejected_frames", c.imu_rejected);
    health.set("cmc_imu_from_rates_frames", c.imu_from_rates);
  }

  // A published frame (its write failed or not): processed, with its latencies.
  void record_latencies(const JoinedFrame& frame, std::uint64_t frames_done) {
    auto& health = node_.health();
    health.add_processed();
    // End to end since the camera image, and since the newest input this output needed (the pipeline's
    // own latency, without the wait for a radar scan sensed after the image).
    const std::int64_t published_ns = runtime::wall_time_ns();
    health.record_latency_ns(published_ns - frame.source_stamp_ns);
    input_latency_.record(published_ns - std::max(frame.source_stamp_ns, frame.radar_source_ns));
    if (frames_done % 30 == 0) publish_input_latency();
  }

  void publish_input_latency() {
    node_.health().set("input_latency_p50_us", input_latency_.percentile_us(0.50));
    node_.health().set("input_latency_p99_us", input_latency_.percentile_us(0.99));
  }

  void save_snapshot(std::uint32_t frame, std::int64_t stamp_ns, bool periodic) {
    const auto bytes = persistence_.before_publish(tracker_, {sequence_, frame, stamp_ns}, periodic,
                                                   runtime::monotonic_ns());
    if (bytes.empty()) return;
    usvt_msg_TrackerSnapshot msg{};
    dds::fill_header(msg.header, sequence_, frame, 0, {++snapshot_seq_, runtime::wall_time_ns()});
    dds::copy_string(msg.tracker, kind_name_);
    msg.next_id = tracker_.last_id() + 1;
    msg.format_version = 1;
    msg.state._buffer = const_cast<std::uint8_t*>(bytes.data());
    msg.state._length = msg.state._maximum = static_cast<uint32_t>(bytes.size());
    msg.state._release = false;
    if (auto s = io_.state.writer.write(msg); !s.is_ok()) log::get().warn("snapshot: {}", s.to_string());
  }

  // A completed sequence: reported, the tracks file synced; kFinished with --exit-after-sequence.
  dds::Pass finish_sequence(std::int64_t now) {
    const auto end =
        join_.take_completed(now, {persistence_.resumed(), frame_order_.sequence(), frame_order_.newest()});
    if (!end) return dds::Pass::kContinue;
    auto& logger = log::get();
    const std::uint64_t frames_done = join_.counters().frames_released;
    const std::uint64_t frames_backwards = join_.counters().frames_refused;
    publish_input_latency();
    persistence_.sync(runtime::monotonic_ns());
    if (frames_done < end->camera_frames && node_.options().lockstep && !persistence_.resumed()) {
      // Lockstep loses nothing by design: a frame that never came is a fault upstream, and the tracks miss
      // it.
      node_.health().set("frames_missing_at_end", end->camera_frames - frames_done);
      logger.error(
          "{}: {} of {} announced frames came to the tracker in lockstep; the input was quiet for {} s "
          "after the end of the sequence, so the rest were lost upstream (the tracks lack them)",
          end->sequence, frames_done, end->camera_frames,
          FrameJoinOptions{}.lockstep_stall_ns / 1'000'000'000);
      frames_lost_ = true;
    } else if (frames_done < end->camera_frames) {
      node_.health().set("frames_missing_at_end", end->camera_frames - frames_done);
      logger.warn(
          "{}: {} of {} announced frames tracked by this process (the rest were lost upstream or "
          "before a restart)",
          end->sequence, frames_done, end->camera_frames);
    }
    if (frames_backwards > 0)
      logger.warn("{}: {} frames refused, they went backwards", end->sequence, frames_backwards);
    logger.info("{}: end of sequence after {} frames, {} track rows{}", end->sequence, frames_done,
                persistence_.rows_written(), options_.out_path.empty() ? "" : " -> " + options_.out_path);
    node_.service().status("sequence " + end->sequence + " done");
    if (!options_.exit_after_sequence) return dds::Pass::kContinue;
    (void)dds_wait_for_acks(io_.tracks.writer.handle(), DDS_SECS(5));
    return dds::Pass::kFinished;
  }

  dds::Node& node_;
  Endpoints& io_;
  bool frames_lost_ = false;  // a lockstep sequence ended without all its frames
  const TrackOptions& options_;
  const TrackerConfig& config_;
  Tracker& tracker_;
  Persistence& persistence_;
  CameraMotionSelector& cmc_;
  const bool need_pose_;
  const char* const kind_name_;
  FrameJoin join_;
  FrameOrder frame_order_;
  std::uint32_t last_motion_frame_ = 0;
  // A source stamp is when the sample entered this run: usvt-play's write time for a replayed one.
  dds::EntryTime detections_entry_, clusters_entry_;
  LatencyWindow input_latency_;
  std::vector<dataset::TrackRow> rows_;
  std::uint64_t seq_ = 0, snapshot_seq_ = 0;
  std::string sequence_;
};

}  // namespace

int run_dds_node(int argc, char** argv) {
  CLI::App app{"usvt-track: multi-object tracking with RCM (DDS process)"};
  dds::NodeOptions options;
  dds::add_node_options(app, options);
  TrackOptions track_options;
  add_track_options(app, track_options);
  CLI11_PARSE(app, argc, argv);
  dds::Node node("track", options);
  auto& logger = log::get();

  const auto config = load_config(options.config, track_options);
  if (!config) return runtime::kExitUsage;
  auto tracker = make_tracker(*config);
  if (!tracker) {
    logger.error("{}", tracker.status().to_string());
    return runtime::kExitUsage;
  }
  Persistence persistence(track_options.out_path, track_options.state_file, track_options.run_id,
                          node.health());
  if (!persistence.start(**tracker, runtime::monotonic_ns())) return runtime::kExitUsage;
  if (!node.start().is_ok()) return runtime::kExitDdsSetup;

  CameraMotionSelector cmc(config->cmc);
  const bool need_pose = cmc.needs_attitude() || (config->fusion.enabled && !track_options.no_radar);
  auto endpoints = make_endpoints(node, need_pose, !track_options.no_radar);
  auto loop = dds::StageLoop::create(node);
  Status setup = dds::first_error(endpoints, loop);
  if (setup.is_ok()) setup = attach(*loop, *endpoints);
  if (!setup.is_ok()) {
    logger.error("creating DDS endpoints: {}", setup.to_string());
    return runtime::kExitDdsSetup;
  }

  TrackStage stage(node, *endpoints, track_options, *config, **tracker, persistence, cmc);
  dds::StageLoop::Options loop_options;
  loop_options.ready_status = stage.ready_status();
  loop_options.wait_timeout = std::chrono::milliseconds(100);
  const auto end = loop->run(loop_options, [&](const auto& triggered) { return stage.pass(triggered); });
  if (end == dds::LoopEnd::kStopped) stage.stopped();
  if (end == dds::LoopEnd::kFinished && stage.frames_lost()) return runtime::kExitFailure;
  return dds::exit_code(end);
}

}  // namespace usvt::track
