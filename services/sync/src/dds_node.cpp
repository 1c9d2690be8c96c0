// usvt-sync as a DDS process.
#include "dds_node.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/entry_time.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"
#include "usvt/dds/stage_loop.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/sync/calibration_source.hpp"
#include "usvt/sync/stream_ends.hpp"
#include "usvt/sync/synchronizer.hpp"

namespace usvt::sync {

namespace {

using dds::Owned;
using dds::QosProfile;

using dds::make_input;
using dds::take_all;

// SyncedFrame.flags is copied bit for bit between the library and the wire: every SyncFlag must equal its
// SYNC_* constant in idl/sync.idl.
static_assert(kSyncRadarLess == usvt_msg_SYNC_RADAR_LESS, "SYNC_RADAR_LESS");
static_assert(kSyncPoseExtrapolated == usvt_msg_SYNC_POSE_EXTRAPOLATED, "SYNC_POSE_EXTRAPOLATED");
static_assert(kSyncNoPose == usvt_msg_SYNC_NO_POSE, "SYNC_NO_POSE");
static_assert(kSyncLateRadar == usvt_msg_SYNC_LATE_RADAR, "SYNC_LATE_RADAR");
static_assert(kSyncNoCalibration == usvt_msg_SYNC_NO_CALIBRATION, "SYNC_NO_CALIBRATION");
static_assert(kSyncCompVelocityComputed == usvt_msg_SYNC_COMP_VELOCITY_COMPUTED,
              "SYNC_COMP_VELOCITY_COMPUTED");
static_assert(kSyncForcedRelease == usvt_msg_SYNC_FORCED_RELEASE, "SYNC_FORCED_RELEASE");

struct CalibrationSettings {
  std::string file;
  std::uint32_t width = 0, height = 0;
};

struct Endpoints {
  dds::Input<usvt_msg_CameraImage> camera;
  dds::Input<usvt_msg_RadarScan> radar;
  dds::Input<usvt_msg_GpsFix> gps;
  dds::Input<usvt_msg_ImuSample> imu;
  dds::Input<usvt_msg_SequenceInfo> info;
  dds::Input<usvt_msg_EndOfSequence> eos;
  dds::Output<usvt_msg_SyncedFrame> frames;
  dds::Output<usvt_msg_Calibration> calibration;  // latched
};

Expected<Endpoints> make_endpoints(const dds::Node& node) {
  const auto& p = node.participant();
  const QosProfile sensor = node.data_qos(QosProfile::kSensor);
  const QosProfile reliable = node.data_qos(QosProfile::kReliable);
  auto camera = make_input<usvt_msg_CameraImage>(p, dds::topics::kCameraImage, sensor);
  auto radar = make_input<usvt_msg_RadarScan>(p, dds::topics::kRadarScan, sensor);
  auto gps = make_input<usvt_msg_GpsFix>(p, dds::topics::kGpsFix, sensor, 64);
  auto imu = make_input<usvt_msg_ImuSample>(p, dds::topics::kImuSample, sensor, 64);
  auto info = make_input<usvt_msg_SequenceInfo>(p, dds::topics::kSequenceInfo, QosProfile::kLatched);
  auto eos = make_input<usvt_msg_EndOfSequence>(p, dds::topics::kEndOfSequence, reliable);
  auto frames = dds::make_output<usvt_msg_SyncedFrame>(p, dds::topics::kSyncedFrame, reliable);
  auto calibration =
      dds::make_output<usvt_msg_Calibration>(p, dds::topics::kCalibration, QosProfile::kLatched);
  if (auto s = dds::first_error(camera, radar, gps, imu, info, eos, frames, calibration); !s.is_ok())
    return s;
  return Endpoints{std::move(*camera), std::move(*radar), std::move(*gps),    std::move(*imu),
                   std::move(*info),   std::move(*eos),   std::move(*frames), std::move(*calibration)};
}

// Without --dataset: the calibration of sync.calibration.file, loaded into `synchronizer` now; false (logged)
// when there is none or it is bad.
bool load_calibration_file(const CalibrationSettings& settings, const std::string& config_path,
                           Synchronizer& synchronizer, std::optional<CalibrationFile>& file) {
  auto& logger = log::get();
  if (settings.file.empty()) {
    logger.error("{}: no calibration: set sync.calibration.file or pass --dataset", config_path);
    return false;
  }
  file.emplace(settings.file, CalibrationFile::Options{settings.width, settings.height});
  auto calib = file->load();
  if (!calib) {
    logger.error("{}", calib.status().to_string());
    return false;
  }
  if (auto s = synchronizer.set_calibration(*calib); !s.is_ok()) {
    logger.error("{}", s.to_string());
    return false;
  }
  return true;
}

// The stage's work in each loop pass: calibration reloads, new sequences, the sensor samples into the
// synchronizer, the ends of the streams, the released frames out, the health.
class SyncStage {
 public:
  SyncStage(dds::Node& node, Endpoints& endpoints, Synchronizer& synchronizer,
            std::optional<dataset::Dataset> dataset, std::optional<CalibrationFile> calib_file,
            int eos_grace_ms)
      : node_(node),
        io_(endpoints),
        synchronizer_(synchronizer),
        dataset_(std::move(dataset)),
        calib_file_(std::move(calib_file)),
        eos_grace_ms_(eos_grace_ms),
        lockstep_(node.options().lockstep),
        stream_ends_(std::int64_t{eos_grace_ms} * 1'000'000, lockstep_) {}

  [[nodiscard]] bool from_dataset() const { return dataset_.has_value(); }
  // SIGHUP (runtime thread): the next pass reloads the calibration file if it changed.
  void request_reload() { reload_ = true; }

  // The calibration file's, published at start (latched, for late joiners).
  void publish_initial_calibration() {
    if (!calib_file_) return;
    auto calib = calib_file_->load();
    if (!calib) {
      log::get().error("{}", calib.status().to_string());
      return;
    }
    publish_calibration(*calib);
  }

  dds::Pass pass() {
    if (reload_.exchange(false) && calib_file_) reload_calibration();
    take_sequence_info();
    const std::int64_t now = runtime::monotonic_ns();
    take_sensor_samples(now);
    end_streams(now);
    publish_frames(now);
    publish_health();
    return dds::Pass::kContinue;
  }

 private:
  void publish_calibration(const Calibration& calib) {
    usvt_msg_Calibration msg;
    dds::to_message(calib, "camera0", ++calib_revision_, msg);
    if (auto s = io_.calibration.writer.write(msg); !s.is_ok()) log::get().error("{}", s.to_string());
  }

  void reload_calibration() {
    auto& logger = log::get();
    auto changed = calib_file_->reload_if_changed();
    if (!changed) {
      logger.error("calibration reload: {} (keeping the previous one)", changed.status().to_string());
      node_.health().add_error();
    } else if (*changed) {
      if (auto s = synchronizer_.set_calibration(**changed); s.is_ok()) {
        publish_calibration(**changed);
        logger.info("calibration reloaded from {}", calib_file_->path());
      } else {
        logger.error("{}", s.to_string());
      }
    }
  }

  void take_sequence_info() {
    for (auto& s : take_all(io_.info, node_.health())) {
      if (sequence_ == s->sequence_name) continue;
      // A new sequence starts from scratch; the first one keeps what arrived ahead of its (latched) info.
      if (!sequence_.empty()) {
        synchronizer_.reset();
        stream_ends_.reset();
      }
      sequence_ = s->sequence_name;
      node_.service().status("synchronising " + sequence_);
      synchronizer_.set_expected_streams(s->has_radar, s->has_gps, s->has_imu);
      log::get().info("sequence {}: radar {}, gps {}, imu {}", sequence_, s->has_radar, s->has_gps,
                      s->has_imu);
      if (dataset_) load_sequence_calibration();
    }
  }

  // Replay: the calibration of the sequence just announced, from the dataset.
  void load_sequence_calibration() {
    auto& logger = log::get();
    auto& health = node_.health();
    auto paths = dataset_->sequence(sequence_);
    if (!paths) {
      logger.error("{}", paths.status().to_string());
      health.add_error();
      return;
    }
    auto seqinfo = dataset::read_seqinfo(paths->seqinfo);
    auto calib =
        seqinfo ? dataset::load_calibration(*paths, *seqinfo) : Expected<Calibration>(seqinfo.status());
    if (!calib) {
      logger.error("{}", calib.status().to_string());
      health.add_error();
    } else if (auto st = synchronizer_.set_calibration(*calib); !st.is_ok()) {
      logger.error("{}", st.to_string());
      health.add_error();
    } else {
      publish_calibration(*calib);
    }
  }

  void take_sensor_samples(std::int64_t now) {
    auto& health = node_.health();
    for (auto& s : take_all(io_.radar, health)) {
      health.record_received(dds::topics::kRadarScan, s->header.seq);
      stream_ends_.received(Stream::kRadar, s->header.seq, now);
      radar_sources_[s->header.frame] = radar_entry_.of(io_.radar.reader, s, s->header.source_stamp_ns);
      if (radar_sources_.size() > kMaxRadarSources) radar_sources_.erase(radar_sources_.begin());
      synchronizer_.push_radar(dds::from_message(s.get()));
    }
    for (auto& s : take_all(io_.gps, health)) {
      health.record_received(dds::topics::kGpsFix, s->header.seq);
      stream_ends_.received(Stream::kGps, s->header.seq, now);
      synchronizer_.push_gps(dds::from_message(s.get()));
    }
    for (auto& s : take_all(io_.imu, health)) {
      health.record_received(dds::topics::kImuSample, s->header.seq);
      stream_ends_.received(Stream::kImu, s->header.seq, now);
      synchronizer_.push_imu(dds::from_message(s.get()));
    }
    for (auto& s : take_all(io_.camera, health)) {
      health.record_received(dds::topics::kCameraImage, s->header.seq);
      stream_ends_.received(Stream::kCamera, s->header.seq, now);
      CameraFrameMeta meta{s->header.sequence_name, s->header.frame, s->header.stamp_ns, s->header.seq,
                           lockstep_ ? 0 : now};
      synchronizer_.push_camera(meta);
      camera_samples_[s->header.frame] = {s->header.seq,
                                          camera_entry_.of(io_.camera.reader, s, s->header.source_stamp_ns)};
    }
    for (auto& s : take_all(io_.eos, health)) {
      // The marker carries each stream's last sequence number (its writer's count).
      stream_ends_.end_of_sequence({s->camera_frames, s->radar_scans, s->gps_fixes, s->imu_samples}, now);
    }
  }

  void end_streams(std::int64_t now) {
    const bool all_ended_before = stream_ends_.all_ended();
    for (const auto& e : stream_ends_.poll(now)) {
      synchronizer_.mark_end_of_stream(e.stream);
      if (e.given_up) {
        log::get().warn(
            "{}: {} stream ended without its last sample (seq {} of {}), quiet {} ms after the "
            "end-of-sequence marker",
            sequence_, to_string(e.stream), stream_ends_.last_seq(e.stream), stream_ends_.announced(e.stream),
            eos_grace_ms_);
        node_.health().set("streams_given_up_at_end", stream_ends_.given_up());
      }
    }
    if (!all_ended_before && stream_ends_.all_ended())
      node_.service().status("sequence " + sequence_ + " ended");
  }

  void publish_frames(std::int64_t now) {
    auto& health = node_.health();
    // A lockstep replay releases no frame before the sequence info came: the sequence's calibration is loaded
    // then, and the latched info may arrive after the first sensor samples. Frames released before it would
    // carry unprojected radar points, and the run would depend on timing.
    if (lockstep_ && dataset_ && sequence_.empty()) {
      warn_if_held_for_info(now);
      return;
    }
    for (const auto& frame : synchronizer_.poll(now, lockstep_)) {
      dds::SyncedFrameMessage message;
      std::pair<std::uint64_t, std::int64_t> camera_sample{0, runtime::wall_time_ns()};
      if (const auto it = camera_samples_.find(frame.frame); it != camera_samples_.end()) {
        camera_sample = it->second;
        camera_samples_.erase(camera_samples_.begin(), std::next(it));
      }
      const std::int64_t camera_source_ns = camera_sample.second;
      if (const auto it = radar_sources_.find(frame.radar_frame);
          frame.radar_frame != 0 && it != radar_sources_.end())
        camera_sample.second = std::max(camera_sample.second, it->second);
      dds::to_message(frame, camera_sample.first, synchronizer_.calibration_revision(),
                      {++seq_, camera_sample.second}, message);
      const auto written = dds::write_output(node_, io_.frames.writer, message.msg);
      if (written == dds::WriteResult::kCancelled) break;
      if (written == dds::WriteResult::kDropped) continue;
      health.add_processed();
      // Camera image published -> synced frame published: includes the wait for the frame's radar scan.
      health.record_latency_ns(runtime::wall_time_ns() - camera_source_ns);
    }
  }

  // A lockstep stall without a word otherwise: camera images arrived, but no sequence info, so no frame goes
  // out. Said once, 5 s after the first held image.
  void warn_if_held_for_info(std::int64_t now) {
    if (camera_samples_.empty() || held_warned_) return;
    if (held_since_ns_ == 0) held_since_ns_ = now;
    if (now - held_since_ns_ < 5'000'000'000) return;
    held_warned_ = true;
    log::get().warn(
        "lockstep: {} camera images held for 5 s without a sequence info on '{}' (usvt-ingest "
        "publishes it before a replayed sequence; is an ingest of this replay on the domain?)",
        camera_samples_.size(), dds::topics::kSequenceInfo);
    node_.service().status("waiting for the sequence info");
    node_.health().set("held_for_sequence_info", 1);
  }

  void publish_health() {
    auto& health = node_.health();
    const auto& c = synchronizer_.counters();
    health.set("frames_released", c.frames_released);
    health.set("radar_less", c.radar_less);
    health.set("late_radar", c.late_radar);
    health.set("pose_extrapolated", c.pose_extrapolated);
    health.set("no_pose", c.no_pose);
    health.set("non_finite_points_dropped", c.non_finite_points_dropped);
  }

  dds::Node& node_;
  Endpoints& io_;
  Synchronizer& synchronizer_;
  std::optional<dataset::Dataset> dataset_;
  std::optional<CalibrationFile> calib_file_;
  const int eos_grace_ms_;
  const bool lockstep_;
  std::atomic<bool> reload_{false};
  std::uint64_t calib_revision_ = 0;
  std::uint64_t seq_ = 0;
  // A stream ends from the end-of-sequence marker and the writer's sequence numbers, never from how many
  // samples this process received (a restarted process never receives what was published while it was down).
  StreamEnds stream_ends_;
  std::string sequence_;
  std::int64_t held_since_ns_ = 0;  // lockstep: monotonic time of the first image held for the sequence info
  bool held_warned_ = false;
  std::map<std::uint32_t, std::pair<std::uint64_t, std::int64_t>>
      camera_samples_;  // frame -> (seq, source stamp)
  // Radar scan frame -> source stamp: a synced frame entered the pipeline when the newer of its camera image
  // and its radar scan did, so downstream latencies exclude the wait for a scan that is sensed later.
  std::map<std::uint32_t, std::int64_t> radar_sources_;
  static constexpr std::size_t kMaxRadarSources = 256;
  // A source stamp is when the sample entered this run: usvt-play's write time for a replayed one.
  dds::EntryTime camera_entry_, radar_entry_;
};

}  // namespace

int run_dds_node(int argc, char** argv) {
  CLI::App app{"usvt-sync: time synchronisation and calibration stage (DDS process)"};
  dds::NodeOptions options;
  dds::add_node_options(app, options);
  unsigned downstream_readers = 1;
  app.add_option("--downstream-readers", downstream_readers, "lockstep: readers of the output to wait for")
      ->capture_default_str();
  int eos_grace_ms = 2000;
  app.add_option("--eos-grace-ms", eos_grace_ms,
                 "after the end-of-sequence marker, a stream whose last sample may never come (this process "
                 "restarted or started late, samples lost, or not lockstep) ends once quiet this long")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  std::string dataset_root;
  app.add_option("--dataset", dataset_root,
                 "replay: take each sequence's calibration from this dataset (else sync.calibration.file)");
  CLI11_PARSE(app, argc, argv);
  dds::Node node("sync", options);
  auto& logger = log::get();

  auto loaded = dds::load_stage_config(options.config, [](config::ConfigReader& r) {
    CalibrationSettings calib;
    calib.file = r.optional<std::string>("sync.calibration.file", "");
    calib.width = r.optional<unsigned>("sync.calibration.image_width", 0U);
    calib.height = r.optional<unsigned>("sync.calibration.image_height", 0U);
    return std::make_pair(read_sync_config(r, "sync"), calib);
  });
  if (!loaded) {
    logger.error("{}", loaded.status().to_string());
    return runtime::kExitUsage;
  }
  std::optional<dataset::Dataset> dataset;
  if (!dataset_root.empty()) {
    auto opened = dataset::Dataset::open(dataset_root);
    if (!opened) {
      logger.error("{}", opened.status().to_string());
      return runtime::kExitUsage;
    }
    dataset = std::move(*opened);
  }
  Synchronizer synchronizer(loaded->first);
  std::optional<CalibrationFile> calib_file;
  if (!dataset && !load_calibration_file(loaded->second, options.config, synchronizer, calib_file))
    return runtime::kExitUsage;
  if (!node.start().is_ok()) return runtime::kExitDdsSetup;

  auto endpoints = make_endpoints(node);
  auto loop = dds::StageLoop::create(node);
  Status setup = dds::first_error(endpoints, loop);
  if (setup.is_ok()) {
    for (dds_entity_t r :
         {endpoints->camera.reader.handle(), endpoints->radar.reader.handle(), endpoints->gps.reader.handle(),
          endpoints->imu.reader.handle(), endpoints->info.reader.handle(), endpoints->eos.reader.handle()}) {
      if (setup.is_ok()) setup = loop->attach(r);
    }
  }
  if (!setup.is_ok()) {
    logger.error("creating DDS endpoints failed: {}", setup.to_string());
    return runtime::kExitDdsSetup;
  }

  SyncStage stage(node, *endpoints, synchronizer, std::move(dataset), std::move(calib_file), eos_grace_ms);
  auto reload_registration = loop->on_reload([&stage] { stage.request_reload(); });
  stage.publish_initial_calibration();
  const std::string ready = stage.from_dataset() ? "waiting for a sequence" : "synchronising";
  const auto end = loop->run(
      {ready, endpoints->frames.writer.handle(), downstream_readers, std::chrono::milliseconds(100)},
      [&](const auto&) { return stage.pass(); });
  if (end == dds::LoopEnd::kStopped) logger.info("stopping after {} frames", node.health().processed());
  return dds::exit_code(end);
}

}  // namespace usvt::sync
