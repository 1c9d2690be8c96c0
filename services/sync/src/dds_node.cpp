// usvt-sync as a DDS process.
#include "dds_node.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <map>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/entry_time.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"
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
    return 2;
  }
  const SyncConfig config = loaded->first;
  const CalibrationSettings calib_settings = loaded->second;
  std::optional<dataset::Dataset> dataset;
  if (!dataset_root.empty()) {
    auto opened = dataset::Dataset::open(dataset_root);
    if (!opened) {
      logger.error("{}", opened.status().to_string());
      return 2;
    }
    dataset = std::move(*opened);
  }
  std::optional<CalibrationFile> calib_file;
  Synchronizer synchronizer(config);
  if (!dataset) {
    if (calib_settings.file.empty()) {
      logger.error("{}: no calibration: set sync.calibration.file or pass --dataset", options.config);
      return 2;
    }
    calib_file.emplace(calib_settings.file,
                       CalibrationFile::Options{calib_settings.width, calib_settings.height});
    auto calib = calib_file->load();
    if (!calib) {
      logger.error("{}", calib.status().to_string());
      return 2;
    }
    if (auto s = synchronizer.set_calibration(*calib); !s.is_ok()) {
      logger.error("{}", s.to_string());
      return 2;
    }
  }
  if (!node.start().is_ok()) return 3;

  const auto& p = node.participant();
  const QosProfile sensor = node.data_qos(QosProfile::kSensor);
  auto camera = make_input<usvt_msg_CameraImage>(p, dds::topics::kCameraImage, sensor);
  auto radar = make_input<usvt_msg_RadarScan>(p, dds::topics::kRadarScan, sensor);
  auto gps = make_input<usvt_msg_GpsFix>(p, dds::topics::kGpsFix, sensor, 64);
  auto imu = make_input<usvt_msg_ImuSample>(p, dds::topics::kImuSample, sensor, 64);
  auto info = make_input<usvt_msg_SequenceInfo>(p, dds::topics::kSequenceInfo, QosProfile::kLatched);
  auto eos = make_input<usvt_msg_EndOfSequence>(p, dds::topics::kEndOfSequence,
                                                node.data_qos(QosProfile::kReliable));
  auto out_topic = dds::Topic<usvt_msg_SyncedFrame>::create(p, dds::topics::kSyncedFrame);
  auto calib_topic = dds::Topic<usvt_msg_Calibration>::create(p, dds::topics::kCalibration);
  if (!camera || !radar || !gps || !imu || !info || !eos || !out_topic || !calib_topic) {
    logger.error("creating DDS endpoints failed: {}",
                 dds::first_error(camera, radar, gps, imu, info, eos, out_topic, calib_topic).to_string());
    return 3;
  }
  auto writer =
      dds::Writer<usvt_msg_SyncedFrame>::create(p, *out_topic, node.data_qos(QosProfile::kReliable));
  auto calib_writer = dds::Writer<usvt_msg_Calibration>::create(p, *calib_topic, QosProfile::kLatched);
  auto waitset = dds::WaitSet::create(p);
  if (!writer || !calib_writer || !waitset) {
    logger.error("creating DDS endpoints failed: {}",
                 dds::first_error(writer, calib_writer, waitset).to_string());
    return 3;
  }
  dds_attach_t id = 0;
  for (dds_entity_t r : {camera->reader.handle(), radar->reader.handle(), gps->reader.handle(),
                         imu->reader.handle(), info->reader.handle(), eos->reader.handle()}) {
    if (!waitset->attach_reader(r, ++id).is_ok()) return 3;
  }
  std::atomic<bool> reload{false};
  auto registration_1 = node.service().on_stop([&] { waitset->wake(); });
  auto registration_2 = node.service().on_reload([&] {
    reload = true;
    waitset->wake();
  });

  std::uint64_t calib_revision = 0;
  const auto publish_calibration = [&](const Calibration& calib) {
    usvt_msg_Calibration msg;
    dds::to_message(calib, "camera0", ++calib_revision, msg);
    if (auto s = calib_writer->write(msg); !s.is_ok()) logger.error("{}", s.to_string());
  };
  if (calib_file) publish_calibration(*calib_file->load());

  std::uint64_t seq = 0;
  // A stream ends from the end-of-sequence marker and the writer's sequence numbers, never from how many
  // samples this process received (a restarted process never receives what was published while it was down).
  StreamEnds stream_ends(std::int64_t{eos_grace_ms} * 1'000'000, options.lockstep);
  std::string sequence;
  std::map<std::uint32_t, std::pair<std::uint64_t, std::int64_t>>
      camera_samples;  // frame -> (seq, source stamp)
  // Radar scan frame -> source stamp: a synced frame entered the pipeline when the newer of its camera image
  // and its radar scan did, so downstream latencies exclude the wait for a scan that is sensed later.
  std::map<std::uint32_t, std::int64_t> radar_sources;
  constexpr std::size_t kMaxRadarSources = 256;
  // A source stamp is when the sample entered this run: usvt-play's write time for a replayed one.
  dds::EntryTime camera_entry, radar_entry;
  auto& health = node.health();
  // Lockstep: take no input before the consumer of the output is there (its samples would be lost).
  if (!node.wait_for_downstream(writer->handle(), downstream_readers).is_ok()) return 0;
  node.service().ready(dataset ? "waiting for a sequence" : "synchronising");
  while (!node.service().stop_requested()) {
    node.service().heartbeat();
    auto woke = waitset->wait(std::chrono::milliseconds(100));
    if (!woke) {
      logger.error("{}", woke.status().to_string());
      return 4;
    }
    if (reload.exchange(false) && calib_file) {
      auto changed = calib_file->reload_if_changed();
      if (!changed) {
        logger.error("calibration reload: {} (keeping the previous one)", changed.status().to_string());
        health.add_error();
      } else if (*changed) {
        if (auto s = synchronizer.set_calibration(**changed); s.is_ok()) {
          publish_calibration(**changed);
          logger.info("calibration reloaded from {}", calib_file->path());
        } else {
          logger.error("{}", s.to_string());
        }
      }
    }
    for (auto& s : take_all(*info, health)) {
      if (sequence == s->sequence_name) continue;
      // A new sequence starts from scratch; the first one keeps what arrived ahead of its (latched) info.
      if (!sequence.empty()) {
        synchronizer.reset();
        stream_ends.reset();
      }
      sequence = s->sequence_name;
      node.service().status("synchronising " + sequence);
      synchronizer.set_expected_streams(s->has_radar, s->has_gps, s->has_imu);
      logger.info("sequence {}: radar {}, gps {}, imu {}", sequence, s->has_radar, s->has_gps, s->has_imu);
      if (dataset) {
        auto paths = dataset->sequence(sequence);
        if (!paths) {
          logger.error("{}", paths.status().to_string());
          health.add_error();
          continue;
        }
        auto seqinfo = dataset::read_seqinfo(paths->seqinfo);
        auto calib =
            seqinfo ? dataset::load_calibration(*paths, *seqinfo) : Expected<Calibration>(seqinfo.status());
        if (!calib) {
          logger.error("{}", calib.status().to_string());
          health.add_error();
        } else if (auto st = synchronizer.set_calibration(*calib); !st.is_ok()) {
          logger.error("{}", st.to_string());
          health.add_error();
        } else {
          publish_calibration(*calib);
        }
      }
    }
    const std::int64_t now = runtime::monotonic_ns();
    for (auto& s : take_all(*radar, health)) {
      health.record_received(dds::topics::kRadarScan, s->header.seq);
      stream_ends.received(Stream::kRadar, s->header.seq, now);
      radar_sources[s->header.frame] = radar_entry.of(radar->reader, s, s->header.source_stamp_ns);
      if (radar_sources.size() > kMaxRadarSources) radar_sources.erase(radar_sources.begin());
      synchronizer.push_radar(dds::from_message(s.get()));
    }
    for (auto& s : take_all(*gps, health)) {
      health.record_received(dds::topics::kGpsFix, s->header.seq);
      stream_ends.received(Stream::kGps, s->header.seq, now);
      synchronizer.push_gps(dds::from_message(s.get()));
    }
    for (auto& s : take_all(*imu, health)) {
      health.record_received(dds::topics::kImuSample, s->header.seq);
      stream_ends.received(Stream::kImu, s->header.seq, now);
      synchronizer.push_imu(dds::from_message(s.get()));
    }
    for (auto& s : take_all(*camera, health)) {
      health.record_received(dds::topics::kCameraImage, s->header.seq);
      stream_ends.received(Stream::kCamera, s->header.seq, now);
      CameraFrameMeta meta{s->header.sequence_name, s->header.frame, s->header.stamp_ns, s->header.seq,
                           options.lockstep ? 0 : now};
      synchronizer.push_camera(meta);
      camera_samples[s->header.frame] = {s->header.seq,
                                         camera_entry.of(camera->reader, s, s->header.source_stamp_ns)};
    }
    for (auto& s : take_all(*eos, health)) {
      // The marker carries each stream's last sequence number (its writer's count).
      stream_ends.end_of_sequence({s->camera_frames, s->radar_scans, s->gps_fixes, s->imu_samples}, now);
    }
    const bool all_ended_before = stream_ends.all_ended();
    for (const auto& e : stream_ends.poll(now)) {
      synchronizer.mark_end_of_stream(e.stream);
      if (e.given_up) {
        logger.warn(
            "{}: {} stream ended without its last sample (seq {} of {}), quiet {} ms after the "
            "end-of-sequence marker",
            sequence, to_string(e.stream), stream_ends.last_seq(e.stream), stream_ends.announced(e.stream),
            eos_grace_ms);
        health.set("streams_given_up_at_end", stream_ends.given_up());
      }
    }
    if (!all_ended_before && stream_ends.all_ended())
      node.service().status("sequence " + sequence + " ended");
    for (const auto& frame : synchronizer.poll(now, options.lockstep)) {
      dds::SyncedFrameMessage message;
      std::pair<std::uint64_t, std::int64_t> camera_sample{0, runtime::wall_time_ns()};
      if (const auto it = camera_samples.find(frame.frame); it != camera_samples.end()) {
        camera_sample = it->second;
        camera_samples.erase(camera_samples.begin(), std::next(it));
      }
      const std::int64_t camera_source_ns = camera_sample.second;
      if (const auto it = radar_sources.find(frame.radar_frame);
          frame.radar_frame != 0 && it != radar_sources.end())
        camera_sample.second = std::max(camera_sample.second, it->second);
      dds::to_message(frame, camera_sample.first, synchronizer.calibration_revision(),
                      {++seq, camera_sample.second}, message);
      if (auto s = writer->write(message.msg, node.cancel_flag()); !s.is_ok()) {
        if (s.code() == StatusCode::kCancelled) break;
        logger.error("{}", s.to_string());
        health.add_dropped();
        continue;
      }
      health.add_processed();
      // Camera image published -> synced frame published: includes the wait for the frame's radar scan.
      health.record_latency_ns(runtime::wall_time_ns() - camera_source_ns);
    }
    const auto& c = synchronizer.counters();
    health.set("frames_released", c.frames_released);
    health.set("radar_less", c.radar_less);
    health.set("late_radar", c.late_radar);
    health.set("pose_extrapolated", c.pose_extrapolated);
    health.set("no_pose", c.no_pose);
    health.set("non_finite_points_dropped", c.non_finite_points_dropped);
  }
  logger.info("stopping after {} frames", health.processed());
  return 0;
}

}  // namespace usvt::sync
