// usvt-track as a DDS process.
//
// Join: detections and clusters of the same camera frame are tracked together, frames in increasing order.
// Each input stream arrives in frame order, so when the oldest waiting frames of the two streams differ, the
// older one will never get its partner: it is tracked alone (detections without radar) or dropped (clusters
// without detections), and counted. In live mode a frame whose partner is later than --join-timeout-ms is
// tracked camera-only. In lockstep mode nothing is lost and every frame is joined exactly.
#include "dds_node.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <optional>
#include <vector>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"
#include "usvt/track/cmc.hpp"
#include "usvt/track/tracker.hpp"

namespace usvt::track {

namespace {

using dds::make_input;
using dds::take_all;

// Track rows buffered before an append to the tracks file when no state file sets the rhythm.
constexpr std::size_t kRowsPerAppend = 4096;

struct PendingFrame {
  FrameDetections detections;
  std::int64_t source_stamp_ns = 0;
  std::int64_t arrival_ns = 0;
};

struct PendingClusters {
  FrameClusters clusters;
  std::int64_t source_stamp_ns =
      0;  // when the newer of the frame's camera image and radar scan was published
};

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
  std::string out_path, tracker_name, rcm = "config", state_file;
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
                 "also keep the snapshot in this file and resume from it at start");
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
  bool resumed = false;
  if (!state_file.empty()) {
    std::ifstream in(state_file, std::ios::binary);
    if (in) {
      std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (auto s = (*tracker)->restore(bytes); s.is_ok()) {
        resumed = true;
        logger.info("resumed from {}: last id {}", state_file, (*tracker)->last_id());
      } else {
        logger.error("{}: {} (starting fresh)", state_file, s.to_string());
      }
    }
  }
  if (!node.start().is_ok()) return 3;

  const auto& p = node.participant();
  const auto data_qos = node.data_qos(dds::QosProfile::kReliable);
  auto detections = make_input<usvt_msg_Detections2D>(p, dds::topics::kDetections, data_qos);
  auto clusters = make_input<usvt_msg_RadarClusters>(p, dds::topics::kClusters, data_qos);
  auto eos = make_input<usvt_msg_EndOfSequence>(p, dds::topics::kEndOfSequence, data_qos);
  // track.cmc.mode imu / image_then_imu: the ego attitude of each frame (synced frames) and the calibration.
  CameraMotionSelector cmc(config.cmc);
  const bool need_pose = cmc.needs_attitude();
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
  std::map<std::uint32_t, EgoPose> poses;  // ego pose per camera frame (need_pose only)
  constexpr std::size_t kMaxPoses = 1024;  // bound while detections do not come
  std::uint32_t last_motion_frame = 0;
  auto registration_1 = node.service().on_stop([&] { waitset->wake(); });

  std::map<std::uint32_t, PendingFrame> pending_dets;
  std::map<std::uint32_t, PendingClusters> pending_clusters;
  LatencyWindow input_latency;
  std::vector<dataset::TrackRow> rows;
  std::optional<usvt_msg_EndOfSequence> end;
  std::uint64_t seq = 0, frames_done = 0, snapshot_seq = 0;
  std::int64_t last_input_ns = runtime::monotonic_ns();
  std::string sequence;
  auto& health = node.health();
  const char* kind_name = to_string(config.kind);

  // The tracks file grows by appending; a resumed tracker continues the file its predecessor left, which
  // holds exactly the rows up to its last snapshot (rows and snapshot are written together).
  std::uint64_t rows_written = 0;
  if (!out_path.empty() && !resumed) {
    if (auto s = dataset::write_tracks(out_path, {}); !s.is_ok()) {
      logger.error("{}", s.to_string());
      return 2;
    }
  }
  const auto write_output = [&] {
    if (out_path.empty() || rows.empty()) return;
    std::FILE* f = std::fopen(out_path.c_str(), "ab");
    const std::string text = dataset::format_tracks(rows);
    if (f == nullptr || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0) {
      logger.error("{}: cannot append {} track rows", out_path, rows.size());
      health.add_error();
    } else {
      rows_written += rows.size();
    }
    if (f != nullptr) std::fclose(f);
    rows.clear();
  };
  const auto save_snapshot = [&](std::uint32_t frame) {
    const auto bytes = (*tracker)->snapshot();
    usvt_msg_TrackerSnapshot msg{};
    dds::fill_header(msg.header, sequence, frame, 0, {++snapshot_seq, runtime::wall_time_ns()});
    dds::copy_string(msg.tracker, kind_name);
    msg.next_id = (*tracker)->last_id() + 1;
    msg.format_version = 1;
    msg.state._buffer = const_cast<std::uint8_t*>(bytes.data());
    msg.state._length = msg.state._maximum = static_cast<uint32_t>(bytes.size());
    msg.state._release = false;
    if (auto s = state_writer->write(msg); !s.is_ok()) logger.warn("snapshot: {}", s.to_string());
    if (!state_file.empty()) {
      write_output();
      const std::string tmp = state_file + ".tmp";
      {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      }
      std::rename(tmp.c_str(), state_file.c_str());
    }
  };
  const auto publish_input_latency = [&] {
    health.set("input_latency_p50_us", input_latency.percentile_us(0.50));
    health.set("input_latency_p99_us", input_latency.percentile_us(0.99));
  };
  const auto track_frame = [&](PendingFrame&& frame, const FrameClusters* radar,
                               std::int64_t radar_source_ns) -> bool {
    FrameInput input;
    input.frame = frame.detections.frame;
    input.stamp_ns = frame.detections.stamp_ns;
    input.detections = std::move(frame.detections.detections);
    if (input.frame <= last_motion_frame) cmc.reset();  // a new sequence (or a replay): no previous attitude
    last_motion_frame = input.frame;
    const auto pose = poses.find(input.frame);
    input.motion = cmc.select(frame.detections.motion, pose != poses.end() ? &pose->second : nullptr);
    if (need_pose) {
      poses.erase(poses.begin(), pose != poses.end() ? std::next(pose) : poses.lower_bound(input.frame));
      const CmcCounters& c = cmc.counters();
      health.set("cmc_image_frames", c.image_used);
      health.set("cmc_imu_frames", c.imu_used);
      health.set("cmc_imu_fallback_frames", c.imu_fallback);
      health.set("cmc_uncompensated_frames", c.no_compensation);
      health.set("cmc_imu_unavailable_frames", c.imu_unavailable);
      health.set("cmc_imu_rejected_frames", c.imu_rejected);
      health.set("cmc_imu_from_rates_frames", c.imu_from_rates);
    }
    if (radar != nullptr && !radar->radar_less) {
      input.radar_available = true;
      input.clusters = radar->clusters;
    }
    const auto outputs = (*tracker)->update(input);
    for (const auto& t : outputs) {
      if (out_path.empty()) break;  // rows are kept only for the tracks file
      dataset::TrackRow row;
      row.frame = input.frame;
      row.id = static_cast<int>(t.id);
      row.box = t.box;
      row.score = t.score;
      row.class_id = t.class_id;
      rows.push_back(row);
    }
    // Without a state file no snapshot bounds the buffered rows: append them in batches.
    if (state_file.empty() && rows.size() >= kRowsPerAppend) write_output();
    ++frames_done;
    if (snapshot_every > 0 && frames_done % static_cast<std::uint64_t>(snapshot_every) == 0)
      save_snapshot(input.frame);  // before publishing: an id others saw is never handed out again
    dds::TrackListMessage message;
    dds::to_message(outputs, frame.detections.sequence, input.frame, input.stamp_ns, kind_name,
                    config.rcm.enabled, radar == nullptr && !no_radar, {++seq, frame.source_stamp_ns},
                    message);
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
    input_latency.record(published_ns - std::max(frame.source_stamp_ns, radar_source_ns));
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
    if (!woke->empty()) last_input_ns = now;
    for (auto& s : take_all(*detections, health)) {
      health.record_received(dds::topics::kDetections, s->header.seq);
      if (sequence != s->header.sequence_name) sequence = s->header.sequence_name;
      pending_dets[s->header.frame] = {dds::from_message(s.get()), s->header.source_stamp_ns, now};
    }
    for (auto& s : take_all(*clusters, health)) {
      health.record_received(dds::topics::kClusters, s->header.seq);
      if (!no_radar)
        pending_clusters[s->header.frame] = {dds::from_message(s.get()), s->header.source_stamp_ns};
    }
    for (auto& s : take_all(*eos, health))
      end = s.get();
    if (need_pose) {
      for (auto& s : take_all(*synced, health)) {
        health.record_received(dds::topics::kSyncedFrame, s->header.seq);
        poses[s->header.frame] = dds::from_message(s->ego);
        if (poses.size() > kMaxPoses) poses.erase(poses.begin());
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
    while (!pending_dets.empty() && !stopped) {
      auto det = pending_dets.begin();
      // The frame's ego pose comes with its synced frame, which may arrive after the detections: wait for it
      // as for the clusters (a later frame's pose means this one will not come).
      if (need_pose && poses.count(det->first) == 0 && poses.upper_bound(det->first) == poses.end() &&
          (options.lockstep || now - det->second.arrival_ns <= join_timeout_ms * 1'000'000LL)) {
        break;
      }
      if (no_radar) {
        stopped = !track_frame(std::move(det->second), nullptr, 0);
        pending_dets.erase(det);
        continue;
      }
      if (!pending_clusters.empty() && pending_clusters.begin()->first < det->first) {
        pending_clusters.erase(pending_clusters.begin());  // its detections are gone
        health.add("clusters_without_detections");
        continue;
      }
      const auto radar = pending_clusters.find(det->first);
      if (radar != pending_clusters.end()) {
        stopped =
            !track_frame(std::move(det->second), &radar->second.clusters, radar->second.source_stamp_ns);
        pending_clusters.erase(radar);
        pending_dets.erase(det);
      } else if (!pending_clusters.empty() ||
                 (!options.lockstep && now - det->second.arrival_ns > join_timeout_ms * 1'000'000LL)) {
        health.add("camera_only_frames");
        stopped = !track_frame(std::move(det->second), nullptr, 0);
        pending_dets.erase(det);
      } else {
        break;  // wait for this frame's clusters
      }
    }
    // Live mode: frames lost upstream never come; give them up once the input has been quiet for a while.
    const bool given_up = !options.lockstep && now - last_input_ns > eos_grace_ms * 1'000'000LL;
    if (end && pending_dets.empty() && (frames_done >= end->camera_frames || given_up)) {
      publish_input_latency();
      write_output();
      if (frames_done < end->camera_frames) {
        health.set("frames_missing_at_end", end->camera_frames - frames_done);
        logger.warn(
            "{}: {} of {} announced frames tracked by this process (the rest were lost upstream or "
            "before a restart)",
            end->sequence_name, frames_done, end->camera_frames);
      }
      logger.info("{}: end of sequence after {} frames, {} track rows{}", end->sequence_name, frames_done,
                  rows_written, out_path.empty() ? "" : " -> " + out_path);
      node.service().status("sequence " + std::string(end->sequence_name) + " done");
      end.reset();
      if (exit_after_sequence) {
        (void)dds_wait_for_acks(writer->handle(), DDS_SECS(5));
        return 0;
      }
    }
  }
  write_output();
  logger.info("stopping after {} frames", frames_done);
  return 0;
}

}  // namespace usvt::track
