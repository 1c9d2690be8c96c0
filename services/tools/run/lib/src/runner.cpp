#include "usvt/pipeline/runner.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>

#include "usvt/cluster/clusterer.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/ingest/replay_source.hpp"
#include "usvt/sync/synchronizer.hpp"
#include "usvt/track/cmc.hpp"
#include "usvt/track/tracker.hpp"

namespace usvt::pipeline {

namespace {

template <typename Load>
Status load_file(const std::string& path, Load&& load) {
  auto reader = config::ConfigReader::from_file(path);
  if (!reader) return reader.status();
  USVT_RETURN_IF_ERROR(load(*reader));
  USVT_RETURN_IF_ERROR(reader->finish());
  log::get().info("effective configuration of {}:\n{}", path, reader->effective_yaml());
  return Status::ok();
}

// Whether the tracker applies the detector's image-based camera motion (BoT-SORT's compensation, when the
// selector passes the image estimate on): the only use of pixels besides detection itself.
bool uses_image_motion(const PipelineConfig& config) {
  const track::TrackerConfig& t = config.track;
  return config.detect.motion.enabled && t.kind == track::TrackerKind::kBotSort &&
         t.botsort.camera_motion_compensation &&
         (t.cmc.mode == track::CmcMode::kImage || t.cmc.mode == track::CmcMode::kImageThenImu);
}

// Whether camera frames must carry their images. The file detector needs none, unless image camera motion is
// used; then a sequence without images is run without it (said once).
bool needs_pixels(const dataset::SequencePaths& paths, const PipelineConfig& config) {
  if (config.detect.backend != detect::Backend::kFile) return true;
  if (!uses_image_motion(config)) {
    log::get().info("{}: file detector: frames from seqinfo.ini and the camera stamps, images not read",
                    paths.name);
    return false;
  }
  auto info = dataset::read_seqinfo(paths.seqinfo);
  if (!info) return true;  // the replay reports it
  if (!dataset::image_frames(paths, *info).empty()) return true;
  log::get().warn(
      "{}: no images ({}/{}/NNNNNN{}): BoT-SORT runs without camera-motion compensation from "
      "pixels; frames from seqinfo.ini and the camera stamps",
      paths.name, paths.sequence_dir, info->im_dir, info->im_ext);
  return false;
}

// Every camera frame failed (none reached the tracker with its detections): an error, never an empty output.
Status check_some_frame_detected(const dataset::SequencePaths& paths, const ingest::ReplayPlan& plan,
                                 const SequenceStats& stats) {
  if (plan.camera_frames == 0 || stats.frames_detected > 0) return Status::ok();
  return error(StatusCode::kInvalidArgument,
               "every camera frame failed: " + std::to_string(stats.camera_frames) + " of " +
                   std::to_string(plan.camera_frames) + " read from " + paths.sequence_dir + "/" +
                   plan.info.im_dir + " (the warnings above name the missing or corrupt images), " +
                   std::to_string(stats.frames_tracked) + " synchronised, " +
                   std::to_string(stats.detector_failures) + " detector failures; no tracks written");
}

}  // namespace

Expected<PipelineConfig> load_pipeline_config(const std::string& config_dir) {
  PipelineConfig config;
  USVT_RETURN_IF_ERROR(load_file(config_dir + "/sync.yaml", [&](config::ConfigReader& r) {
    config.sync = sync::read_sync_config(r, "sync");
    r.accept_subtree("sync.calibration");  // the process's file; here each sequence's own calibration is used
    return Status::ok();
  }));
  USVT_RETURN_IF_ERROR(load_file(config_dir + "/detect.yaml", [&](config::ConfigReader& r) {
    auto detect = detect::load_detect_config(r, "detect");
    if (!detect) return detect.status();
    config.detect = *detect;
    return Status::ok();
  }));
  USVT_RETURN_IF_ERROR(load_file(config_dir + "/cluster.yaml", [&](config::ConfigReader& r) {
    auto cluster = cluster::load_cluster_config(r, "cluster");
    if (!cluster) return cluster.status();
    config.cluster = *cluster;
    return Status::ok();
  }));
  USVT_RETURN_IF_ERROR(load_file(config_dir + "/track.yaml", [&](config::ConfigReader& r) {
    config.track = track::load_tracker_config(r, "track");
    return Status::ok();
  }));
  return config;
}

Expected<SequenceResult> run_sequence(const dataset::SequencePaths& paths, const PipelineConfig& config,
                                      const Progress& progress) {
  const auto started = std::chrono::steady_clock::now();
  ingest::ReplayOptions replay_options;
  replay_options.streams.radar = config.use_radar;
  replay_options.camera_pixels = needs_pixels(paths, config);
  auto replay = ingest::ReplaySource::open(paths, replay_options);
  if (!replay) return replay.status();
  const auto& plan = (*replay)->plan();

  sync::Synchronizer synchronizer(config.sync);
  const bool has_radar = config.use_radar && plan.radar_files > 0;
  synchronizer.set_expected_streams(has_radar, plan.gps_fixes > 0, plan.imu_samples > 0);
  if (has_radar) {
    auto calib = dataset::load_calibration(paths, plan.info);
    if (!calib) return calib.status();
    USVT_RETURN_IF_ERROR(synchronizer.set_calibration(*calib));
  }

  detect::DetectorConfig detect_config = config.detect;
  if (detect_config.backend == detect::Backend::kFile) detect_config.file.det_path = paths.det;
  if (!replay_options.camera_pixels) detect_config.motion.enabled = false;  // nothing to estimate it from
  auto detector = detect::make_detector(detect_config);
  if (!detector) return detector.status();
  cluster::Clusterer clusterer(config.cluster);
  auto tracker = track::make_tracker(config.track);
  if (!tracker) return tracker.status();
  // Camera-motion source; the IMU estimate needs the camera's intrinsics and mounting.
  track::CameraMotionSelector cmc(config.track.cmc);
  if (cmc.needs_attitude()) {
    auto calib = dataset::load_calibration(paths, plan.info);
    Status camera = calib ? cmc.set_camera(*calib) : calib.status();
    if (!camera.is_ok()) {
      log::get().warn("{}: no IMU camera-motion estimate: {}", paths.name, camera.to_string());
    }
  }

  SequenceResult result;
  result.stats.sequence = paths.name;
  std::map<std::uint32_t, CameraFrame> images;  // camera frames waiting for their sync decision

  const auto track_frames = [&](std::vector<SyncedFrame> frames) -> Status {
    for (auto& synced : frames) {
      track::FrameInput input;
      input.frame = synced.frame;
      input.stamp_ns = synced.stamp_ns;
      const auto image = images.find(synced.frame);
      if (image != images.end()) {
        auto dets = (*detector)->detect(image->second);
        if (dets) {
          ++result.stats.frames_detected;
          input.detections = std::move(dets->detections);
          input.motion = dets->motion;
        } else {
          ++result.stats.detector_failures;
          log::get().warn("{}", dets.status().to_string());
        }
        images.erase(images.begin(), std::next(image));
      }
      input.motion = cmc.select(input.motion, synced.ego);
      input.ego = synced.ego;
      result.stats.detections += input.detections.size();
      const bool radar_less = (synced.flags & kSyncRadarLess) != 0;
      if (radar_less) ++result.stats.radar_less_frames;
      if (has_radar && !radar_less) {
        FrameClusters clusters = clusterer.process(synced);
        input.radar_available = !clusters.radar_less;
        input.clusters = std::move(clusters.clusters);
        result.stats.clusters += input.clusters.size();
      }
      for (const auto& t : (*tracker)->update(input)) {
        result.tracks.push_back(dataset::track_row(synced.frame, t));
        if (t.radar_position_valid || t.world.valid) {
          result.radar.push_back({synced.frame, t.id, t.range_m, t.bearing_deg, t.radar_x_m, t.radar_y_m,
                                  t.radar_velocity_x_mps, t.radar_velocity_y_mps, t.radar_position_valid,
                                  t.world});
        }
      }
      ++result.stats.frames_tracked;
      if (progress) progress(result.stats.frames_tracked, plan.camera_frames);
    }
    return Status::ok();
  };

  while (auto event = (*replay)->next()) {
    if (auto* frame = std::get_if<CameraFrame>(&*event)) {
      ++result.stats.camera_frames;
      sync::CameraFrameMeta meta{frame->sequence, frame->frame, frame->stamp_ns, frame->frame, 0};
      images.emplace(frame->frame, std::move(*frame));
      synchronizer.push_camera(meta);
    } else if (auto* scan = std::get_if<RadarScan>(&*event)) {
      ++result.stats.radar_scans;
      synchronizer.push_radar(std::move(*scan));
    } else if (auto* fix = std::get_if<GpsFix>(&*event)) {
      synchronizer.push_gps(*fix);
    } else if (auto* imu = std::get_if<ImuSample>(&*event)) {
      synchronizer.push_imu(*imu);
    } else if (std::holds_alternative<ingest::EndOfSequence>(*event)) {
      for (auto stream :
           {sync::Stream::kCamera, sync::Stream::kRadar, sync::Stream::kGps, sync::Stream::kImu}) {
        synchronizer.mark_end_of_stream(stream);
      }
    }
    USVT_RETURN_IF_ERROR(track_frames(synchronizer.poll(0, true)));
  }
  USVT_RETURN_IF_ERROR(track_frames(synchronizer.flush()));
  const auto counters = (*replay)->counters();
  result.stats.replay_errors = counters.missing_files + counters.corrupt_images + counters.bad_files +
                               counters.bad_rows + counters.out_of_order;
  result.stats.track_rows = result.tracks.size();
  const track::CmcCounters& motion = cmc.counters();
  result.stats.cmc_imu_frames = motion.imu_used;
  result.stats.cmc_imu_fallback_frames = motion.imu_fallback;
  result.stats.cmc_uncompensated_frames = motion.no_compensation;
  if (cmc.needs_attitude()) {
    log::get().info(
        "{}: camera motion ({}): {} image, {} IMU ({} in place of an invalid image estimate), {} "
        "uncompensated; IMU estimate from body rates on {}, unavailable on {}, rejected on {} frames",
        paths.name, track::to_string(config.track.cmc.mode), motion.image_used, motion.imu_used,
        motion.imu_fallback, motion.no_compensation, motion.imu_from_rates, motion.imu_unavailable,
        motion.imu_rejected);
  }
  result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  USVT_RETURN_IF_ERROR(check_some_frame_detected(paths, plan, result.stats));
  return result;
}

}  // namespace usvt::pipeline
