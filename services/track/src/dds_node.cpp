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
#include <vector>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/entry_time.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"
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

}  // namespace

int run_dds_node(int argc, char** argv) {
  CLI::App app{"usvt-track: multi-object tracking with RCM (DDS process)"};
  dds::NodeOptions options;
  dds::add_node_options(app, options);
  std::string out_path, tracker_name, rcm = "config", state_file, run_id;
  bool no_radar = false, exit_after_sequence = false;
  int join_timeout_ms = 500, snapshot_every = 30, eos_grace_ms = 2000;
  app.add_option("--out", out_path, "also write MOT rows (frame,id,x,y,w,h,score,class,-1,-1) to this file");
  app.add_option("--tracker", tracker_name, "override track.tracker");
  app.add_option("--rcm", rcm, "off, on (the paper's RCM), fusion (RCM + docs/fusion.md) or config")
      ->capture_default_str();
  app.add_flag("--no-radar", no_radar, "camera only: do not subscribe to radar clusters");
  app.add_option("--join-timeout-ms", join_timeout_ms, "live mode: longest wait for a frame's clusters")
      ->capture_default_str();
  app.add_option("--snapshot-every", snapshot_every, "publish the restart snapshot every N frames (0: never)")
      ->capture_default_str();
  app.add_option("--state-file", state_file,
                 "also keep the snapshot in this file and resume from it at start (then append to --out)");
  app.add_option("--run-id", run_id,
                 "resume from --state-file only if it was written with this run id (usvt-launch: {run_id})");
  app.add_flag("--exit-after-sequence", exit_after_sequence, "exit once a replayed sequence is complete");
  app.add_option("--eos-grace-ms", eos_grace_ms,
                 "live mode: after the end-of-sequence marker, frames still missing are given up after this "
                 "long without input")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  dds::Node node("track", options);
  auto& logger = log::get();

  auto loaded = dds::load_stage_config(
      options.config, [](config::ConfigReader& r) { return load_tracker_config(r, "track"); });
  if (!loaded) {
    logger.error("{}", loaded.status().to_string());
    return 2;
  }
  TrackerConfig config = std::move(*loaded);
  if (!tracker_name.empty()) {
    const auto kind = tracker_kind_from_string(tracker_name);
    if (!kind) {
      logger.error("--tracker: unknown tracker '{}'", tracker_name);
      return 2;
    }
    config.kind = *kind;
  }
  if (!apply_rcm_mode(config, rcm)) {
    logger.error("--rcm: expected off, on, fusion or config, got '{}'", rcm);
    return 2;
  }
  auto tracker = make_tracker(config);
  if (!tracker) {
    logger.error("{}", tracker.status().to_string());
    return 2;
  }
  Persistence persistence(out_path, state_file, run_id, node.health());
  if (!persistence.start(**tracker, runtime::monotonic_ns())) return 2;
  if (!node.start().is_ok()) return 3;

  const auto& p = node.participant();
  const auto data_qos = node.data_qos(dds::QosProfile::kReliable);
  auto detections = make_input<usvt_msg_Detections2D>(p, dds::topics::kDetections, data_qos);
  auto clusters = make_input<usvt_msg_RadarClusters>(p, dds::topics::kClusters, data_qos);
  auto eos = make_input<usvt_msg_EndOfSequence>(p, dds::topics::kEndOfSequence, data_qos);
  // track.cmc.mode imu / image_then_imu: the ego attitude of each frame (synced frames) and the calibration;
  // fusion: the ego pose of each frame for the tracks' world-frame state.
  CameraMotionSelector cmc(config.cmc);
  const bool need_pose = cmc.needs_attitude() || (config.fusion.enabled && !no_radar);
  std::optional<dds::Input<usvt_msg_SyncedFrame>> synced;
  std::optional<dds::Input<usvt_msg_Calibration>> calibration;
  if (need_pose) {
    auto s = make_input<usvt_msg_SyncedFrame>(p, dds::topics::kSyncedFrame, data_qos, 64);
    auto c = make_input<usvt_msg_Calibration>(p, dds::topics::kCalibration, dds::QosProfile::kLatched, 1);
    if (!s || !c) {
      logger.error("creating DDS endpoints: {}", dds::first_error(s, c).to_string());
      return 3;
    }
    synced.emplace(std::move(*s));
    calibration.emplace(std::move(*c));
  }
  auto tracks_topic = dds::Topic<usvt_msg_TrackList>::create(p, dds::topics::kTracks);
  auto state_topic = dds::Topic<usvt_msg_TrackerSnapshot>::create(p, dds::topics::kTrackerSnapshot);
  if (!detections || !clusters || !eos || !tracks_topic || !state_topic) {
    logger.error("creating DDS endpoints: {}",
                 dds::first_error(detections, clusters, eos, tracks_topic, state_topic).to_string());
    return 3;
  }
  // A deep history: on a lossy link, repairs of a reliable keep-last topic need the sample still there.
  constexpr int kTracksHistory = 64;
  auto writer = dds::Writer<usvt_msg_TrackList>::create(p, *tracks_topic, data_qos, kTracksHistory);
  auto state_writer =
      dds::Writer<usvt_msg_TrackerSnapshot>::create(p, *state_topic, dds::QosProfile::kLatched);
  auto waitset = dds::WaitSet::create(p);
  if (!writer || !state_writer || !waitset) {
    logger.error("creating DDS endpoints: {}", dds::first_error(writer, state_writer, waitset).to_string());
    return 3;
  }
  dds_attach_t id = 0;
  for (dds_entity_t r : {detections->reader.handle(), clusters->reader.handle(), eos->reader.handle()}) {
    if (!waitset->attach_reader(r, ++id).is_ok()) return 3;
  }
  if (need_pose) {
    for (dds_entity_t r : {synced->reader.handle(), calibration->reader.handle()}) {
      if (!waitset->attach_reader(r, ++id).is_ok()) return 3;
    }
  }
  std::uint32_t last_motion_frame = 0;
  auto registration_1 = node.service().on_stop([&] { waitset->wake(); });

  FrameJoinOptions join_options;
  join_options.radar = !no_radar;
  join_options.need_pose = need_pose;
  join_options.lockstep = options.lockstep;
  join_options.join_timeout_ns = join_timeout_ms * 1'000'000LL;
  join_options.eos_grace_ns = eos_grace_ms * 1'000'000LL;
  FrameJoin join(join_options, runtime::monotonic_ns());
  // A source stamp is when the sample entered this run: usvt-play's write time for a replayed one.
  dds::EntryTime detections_entry, clusters_entry;
  LatencyWindow input_latency;
  std::vector<dataset::TrackRow> rows;
  std::uint64_t seq = 0, snapshot_seq = 0;
  std::string sequence;
  auto& health = node.health();
  const char* kind_name = to_string(config.kind);

  // Frames going backwards within a sequence (a restarted replay from frame 1) are refused and counted.
  FrameOrder frame_order;
  if (persistence.resumed()) {
    frame_order.resume(persistence.resumed_sequence(), persistence.resumed_frame(),
                       persistence.resumed_stamp_ns());
  }
  const auto accepts = [&](const FrameDetections& d) {
    return frame_order.accepts(d.sequence, d.frame, d.stamp_ns);
  };
  const auto refuse_backwards = [&](const std::string& name, std::uint32_t frame) {
    health.add("frames_backwards");
    const std::uint64_t refused = join.counters().frames_refused;
    if (worth_logging(refused)) {
      logger.warn("{}: frame {} after frame {}: refused, frames go backwards ({} refused so far)", name,
                  frame, frame_order.newest(), refused);
    }
  };
  const auto save_snapshot = [&](std::uint32_t frame, std::int64_t stamp_ns, bool periodic) {
    const auto bytes =
        persistence.before_publish(**tracker, {sequence, frame, stamp_ns}, periodic, runtime::monotonic_ns());
    if (bytes.empty()) return;
    usvt_msg_TrackerSnapshot msg{};
    dds::fill_header(msg.header, sequence, frame, 0, {++snapshot_seq, runtime::wall_time_ns()});
    dds::copy_string(msg.tracker, kind_name);
    msg.next_id = (*tracker)->last_id() + 1;
    msg.format_version = 1;
    msg.state._buffer = const_cast<std::uint8_t*>(bytes.data());
    msg.state._length = msg.state._maximum = static_cast<uint32_t>(bytes.size());
    msg.state._release = false;
    if (auto s = state_writer->write(msg); !s.is_ok()) logger.warn("snapshot: {}", s.to_string());
  };
  const auto publish_input_latency = [&] {
    health.set("input_latency_p50_us", input_latency.percentile_us(0.50));
    health.set("input_latency_p99_us", input_latency.percentile_us(0.99));
  };
  // `camera_only`: radar is on but the frame's clusters did not come.
  const auto track_frame = [&](JoinedFrame&& frame, bool camera_only) -> bool {
    frame_order.tracked(frame.detections.sequence, frame.detections.frame, frame.detections.stamp_ns);
    FrameInput input;
    input.frame = frame.detections.frame;
    input.stamp_ns = frame.detections.stamp_ns;
    input.detections = std::move(frame.detections.detections);
    if (input.frame <= last_motion_frame) cmc.reset();  // a new sequence (or a replay): no previous attitude
    last_motion_frame = input.frame;
    input.motion = cmc.select(frame.detections.motion, frame.pose ? &*frame.pose : nullptr);
    if (frame.pose) input.ego = *frame.pose;
    if (need_pose) {
      const CmcCounters& c = cmc.counters();
      health.set("cmc_image_frames", c.image_used);
      health.set("cmc_imu_frames", c.imu_used);
      health.set("cmc_imu_fallback_frames", c.imu_fallback);
      health.set("cmc_uncompensated_frames", c.no_compensation);
      health.set("cmc_imu_unavailable_frames", c.imu_unavailable);
      health.set("cmc_imu_rejected_frames", c.imu_rejected);
      health.set("cmc_imu_from_rates_frames", c.imu_from_rates);
    }
    if (frame.clusters && !frame.clusters->radar_less) {
      input.radar_available = true;
      input.clusters = std::move(frame.clusters->clusters);
    }
    const auto outputs = (*tracker)->update(input);
    rows.clear();
    for (const auto& t : outputs) {
      if (out_path.empty()) break;  // rows are kept only for the tracks file
      rows.push_back(dataset::track_row(input.frame, t));
    }
    const std::uint64_t frames_done = join.counters().frames_released;
    // Before publishing: an id others saw is never handed out again, and the rows are on disk first.
    save_snapshot(input.frame, input.stamp_ns,
                  snapshot_every > 0 && frames_done % static_cast<std::uint64_t>(snapshot_every) == 0);
    persistence.append(rows, runtime::monotonic_ns());
    dds::TrackListMessage message;
    dds::to_message(outputs, frame.detections.sequence, input.frame, input.stamp_ns, kind_name,
                    config.rcm.enabled, camera_only, {++seq, frame.source_stamp_ns}, message);
    if (auto s = writer->write(message.msg, node.cancel_flag()); !s.is_ok()) {
      if (s.code() == StatusCode::kCancelled) return false;
      logger.error("{}", s.to_string());
      health.add_dropped();
    }
    health.add_processed();
    // End to end since the camera image, and since the newest input this output needed (the pipeline's
    // own latency, without the wait for a radar scan sensed after the image).
    const std::int64_t published_ns = runtime::wall_time_ns();
    health.record_latency_ns(published_ns - frame.source_stamp_ns);
    input_latency.record(published_ns - std::max(frame.source_stamp_ns, frame.radar_source_ns));
    if (frames_done % 30 == 0) publish_input_latency();
    return true;
  };

  node.service().ready("tracking with " + std::string(kind_name) +
                       (config.fusion.enabled ? " + fusion"
                        : config.rcm.enabled  ? " + RCM"
                                              : ""));
  while (!node.service().stop_requested()) {
    node.service().heartbeat();
    auto woke = waitset->wait(std::chrono::milliseconds(100));
    if (!woke) {
      logger.error("{}", woke.status().to_string());
      return 4;
    }
    const std::int64_t now = runtime::monotonic_ns();
    if (!woke->empty()) join.input_arrived(now);
    for (auto& s : take_all(*detections, health)) {
      health.record_received(dds::topics::kDetections, s->header.seq);
      if (sequence != s->header.sequence_name) sequence = s->header.sequence_name;
      join.add_detections(dds::from_message(s.get()),
                          detections_entry.of(detections->reader, s, s->header.source_stamp_ns), now);
    }
    for (auto& s : take_all(*clusters, health)) {
      health.record_received(dds::topics::kClusters, s->header.seq);
      join.add_clusters(dds::from_message(s.get()),
                        clusters_entry.of(clusters->reader, s, s->header.source_stamp_ns));
    }
    for (auto& s : take_all(*eos, health)) {
      join.end_of_sequence({s->sequence_name, s->last_frame, s->camera_frames});
      frame_order.end_of_sequence(s->sequence_name);
    }
    if (need_pose) {
      for (auto& s : take_all(*synced, health)) {
        health.record_received(dds::topics::kSyncedFrame, s->header.seq);
        join.add_pose(s->header.frame, dds::from_message(s->ego));
      }
      for (auto& s : take_all(*calibration, health)) {
        if (auto st = cmc.set_camera(dds::from_message(s.get())); !st.is_ok()) {
          logger.error("{}", st.to_string());
          health.add_error();
        } else {
          logger.info("camera motion ({}): calibration revision {} from {}", to_string(config.cmc.mode),
                      s->revision, s->source);
        }
      }
    }

    bool stopped = false;
    while (!stopped) {
      auto step = join.next(now, accepts);
      if (!step) break;
      switch (step->kind) {
        case JoinStep::Kind::kRefused:
          refuse_backwards(step->frame.detections.sequence, step->frame.detections.frame);
          break;
        case JoinStep::Kind::kClustersWithoutDetections:
          health.add("clusters_without_detections");
          break;
        case JoinStep::Kind::kTrack:
          if (step->camera_only) health.add("camera_only_frames");
          stopped = !track_frame(std::move(step->frame), step->camera_only);
          break;
      }
    }
    const auto end =
        join.take_completed(now, {persistence.resumed(), frame_order.sequence(), frame_order.newest()});
    if (end) {
      const std::uint64_t frames_done = join.counters().frames_released;
      const std::uint64_t frames_backwards = join.counters().frames_refused;
      publish_input_latency();
      persistence.sync(runtime::monotonic_ns());
      if (frames_done < end->camera_frames) {
        health.set("frames_missing_at_end", end->camera_frames - frames_done);
        logger.warn(
            "{}: {} of {} announced frames tracked by this process (the rest were lost upstream or "
            "before a restart)",
            end->sequence, frames_done, end->camera_frames);
      }
      if (frames_backwards > 0)
        logger.warn("{}: {} frames refused, they went backwards", end->sequence, frames_backwards);
      logger.info("{}: end of sequence after {} frames, {} track rows{}", end->sequence, frames_done,
                  persistence.rows_written(), out_path.empty() ? "" : " -> " + out_path);
      node.service().status("sequence " + end->sequence + " done");
      if (exit_after_sequence) {
        (void)dds_wait_for_acks(writer->handle(), DDS_SECS(5));
        return 0;
      }
    }
  }
  persistence.sync(runtime::monotonic_ns());
  logger.info("stopping after {} frames", join.counters().frames_released);
  return 0;
}

}  // namespace usvt::track
