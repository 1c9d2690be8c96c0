#include "usvt/sync/offline.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <tuple>

#include <spdlog/fmt/fmt.h>

#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/sync/calibration_source.hpp"

namespace usvt::sync {

namespace {

namespace fs = std::filesystem;

Status write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return error(StatusCode::kIoError, path.string() + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) return error(StatusCode::kIoError, path.string() + ": write failed");
  return Status::ok();
}

std::string counters_yaml(const SyncCounters& c, const OfflineResult& r) {
  std::string out;
  auto line = [&](const std::string& key, std::uint64_t value, int indent = 0) {
    out += std::string(static_cast<std::size_t>(indent), ' ') + key + ": " + std::to_string(value) + "\n";
  };
  out += "streams:\n";
  for (int s = 0; s < kNumStreams; ++s) {
    const StreamCounters& sc = c.streams[s];
    out += std::string("  ") + to_string(static_cast<Stream>(s)) + ":\n";
    line("received", sc.received, 4);
    line("accepted", sc.accepted, 4);
    line("duplicates", sc.duplicates, 4);
    line("out_of_order", sc.out_of_order, 4);
    line("late_dropped", sc.late_dropped, 4);
    line("jumps_forward", sc.jumps_forward, 4);
    line("jumps_backward", sc.jumps_backward, 4);
    line("invalid", sc.invalid, 4);
    line("overflow_dropped", sc.overflow_dropped, 4);
  }
  line("frames_released", c.frames_released);
  line("radar_less", c.radar_less);
  line("late_radar", c.late_radar);
  line("forced_releases", c.forced_releases);
  line("pose_extrapolated", c.pose_extrapolated);
  line("no_pose", c.no_pose);
  line("no_calibration", c.no_calibration);
  line("radar_scans_unpaired", c.radar_scans_unpaired);
  line("non_finite_points_dropped", c.non_finite_points_dropped);
  line("comp_velocity_computed", c.comp_velocity_computed);
  line("points_in_image", c.points_in_image);
  line("points_behind_camera", c.points_behind_camera);
  line("points_outside_image", c.points_outside_image);
  line("radar_files", r.radar_files);
  line("radar_files_failed", r.radar_files_failed);
  line("radar_stamps_from_frame", r.radar_stamps_from_frame);
  line("bad_rows", r.bad_rows);
  return out;
}

}  // namespace

std::string sync_flag_names(std::uint32_t flags) {
  static const std::pair<std::uint32_t, const char*> kNames[] = {
      {kSyncRadarLess, "radar_less"},
      {kSyncPoseExtrapolated, "pose_extrapolated"},
      {kSyncNoPose, "no_pose"},
      {kSyncLateRadar, "late_radar"},
      {kSyncNoCalibration, "no_calibration"},
      {kSyncCompVelocityComputed, "comp_velocity_computed"},
      {kSyncForcedRelease, "forced_release"}};
  std::string out;
  for (const auto& [bit, name] : kNames) {
    if ((flags & bit) == 0) continue;
    if (!out.empty()) out += '|';
    out += name;
  }
  return out;
}

std::string frames_csv_header() {
  return "frame,stamp_ns,radar_frame,radar_stamp_ns,time_offset_ns,flags,flag_names,points,points_in_image,"
         "east_m,north_m,up_m,yaw_deg,pitch_deg,roll_deg,velocity_east_mps,velocity_north_mps,velocity_up_"
         "mps,"
         "position_valid,attitude_valid,angular_velocity_x_radps,angular_velocity_y_radps,"
         "angular_velocity_z_radps,rates_valid\n";
}

std::string frames_csv_row(const SyncedFrame& f) {
  std::size_t in_image = 0;
  for (const RadarPoint& p : f.points) {
    if ((p.flags & kPointHasUv) != 0 && (p.flags & (kPointBehindCamera | kPointOutsideImage)) == 0)
      ++in_image;
  }
  const EgoPose& e = f.ego;
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", f.frame,
                     f.stamp_ns, f.radar_frame, f.radar_stamp_ns, f.time_offset_ns, f.flags,
                     sync_flag_names(f.flags), f.points.size(), in_image, e.east_m, e.north_m, e.up_m,
                     e.yaw_deg, e.pitch_deg, e.roll_deg, e.velocity_east_mps, e.velocity_north_mps,
                     e.velocity_up_mps, e.position_valid ? 1 : 0, e.attitude_valid ? 1 : 0,
                     e.angular_velocity_radps[0], e.angular_velocity_radps[1], e.angular_velocity_radps[2],
                     e.rates_valid ? 1 : 0);
}

std::string points_csv(const SyncedFrame& f) {
  std::string out =
      "x,y,z,range,doppler,azimuth,elevation,power,comp_height,comp_velocity,u,v,label,instance,flags,in_"
      "image\n";
  for (const RadarPoint& p : f.points) {
    const bool in_image =
        (p.flags & kPointHasUv) != 0 && (p.flags & (kPointBehindCamera | kPointOutsideImage)) == 0;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.x_m, p.y_m, p.z_m, p.range_m,
                       p.doppler_mps, p.azimuth_deg, p.elevation_deg, p.power_db, p.comp_height_m,
                       p.comp_velocity_mps, p.u_px, p.v_px, p.label, p.instance, p.flags, in_image ? 1 : 0);
  }
  return out;
}

Expected<OfflineResult> run_offline(const OfflineOptions& options) {
  USVT_RETURN_IF_ERROR(validate(options.config));
  auto data = dataset::Dataset::open(options.dataset_root);
  if (!data) return data.status();
  auto paths = data->sequence(options.sequence);
  if (!paths) return paths.status();
  auto info = dataset::read_seqinfo(paths->seqinfo);
  if (!info) return info.status();

  dataset::ParseReport report;
  auto camera_stamps = dataset::camera_timestamps(*paths, *info, 0, &report);
  if (!camera_stamps) return camera_stamps.status();

  Expected<Calibration> calib = Status(StatusCode::kInternal, "unset");
  if (options.calibration_file.empty()) {
    calib = dataset::load_calibration(*paths, *info);
  } else {
    CalibrationFile file(options.calibration_file,
                         CalibrationFile::Options{info->im_width_px, info->im_height_px});
    calib = file.load();
  }
  if (!calib) return calib.status();

  Synchronizer sync(options.config);
  USVT_RETURN_IF_ERROR(sync.set_calibration(*calib));

  OfflineResult result;
  std::vector<RadarScan> scans;
  for (const std::uint32_t frame : dataset::radar_frames(*paths)) {
    ++result.radar_files;
    auto scan = dataset::read_radar_csv(paths->radar(frame), {}, &report);
    if (!scan) {
      ++result.radar_files_failed;
      log::get().warn("usvt-sync: {}", scan.status().to_string());
      continue;
    }
    scan->sequence = options.sequence;
    scan->frame = frame;
    if (scan->stamp_ns == 0 && frame >= 1 && frame <= camera_stamps->size()) {
      scan->stamp_ns = (*camera_stamps)[frame - 1];  // no timestamp column: the file's camera frame time
      ++result.radar_stamps_from_frame;
    }
    scans.push_back(std::move(*scan));
  }
  std::vector<GpsFix> fixes;
  std::vector<ImuSample> imu;
  const bool has_gps = fs::exists(paths->gps);
  const bool has_imu = fs::exists(paths->imu);
  if (has_gps) {
    auto read = dataset::read_gps_csv(paths->gps, &report);
    if (!read) return read.status();
    fixes = std::move(*read);
  }
  if (has_imu) {
    auto read = dataset::read_imu_csv(paths->imu, &report);
    if (!read) return read.status();
    imu = std::move(*read);
  }
  if (!has_gps) log::get().warn("usvt-sync: {}: no GPS stream ({} missing)", options.sequence, paths->gps);
  if (!has_imu) log::get().warn("usvt-sync: {}: no IMU stream ({} missing)", options.sequence, paths->imu);
  if (scans.empty()) log::get().warn("usvt-sync: {}: no radar stream", options.sequence);
  sync.set_expected_streams(!scans.empty(), has_gps, has_imu);

  // One timeline in stamp order (a lockstep decision does not depend on the interleaving; this order keeps
  // the buffers small). Each stream keeps its file order, as a replay would send it.
  enum Kind { kCam = 0, kRadarScan = 1, kGpsFix = 2, kImuSample = 3 };
  struct Event {
    std::int64_t stamp_ns;
    int kind;
    std::size_t index;
  };
  std::vector<Event> events;
  for (std::size_t i = 0; i < camera_stamps->size(); ++i)
    events.push_back({(*camera_stamps)[i], kCam, i});
  const std::int64_t offset = sync.radar_time_offset_ns();
  for (std::size_t i = 0; i < scans.size(); ++i)
    events.push_back({scans[i].stamp_ns + offset, kRadarScan, i});
  for (std::size_t i = 0; i < fixes.size(); ++i)
    events.push_back({fixes[i].stamp_ns, kGpsFix, i});
  for (std::size_t i = 0; i < imu.size(); ++i)
    events.push_back({imu[i].stamp_ns, kImuSample, i});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return std::tie(a.stamp_ns, a.kind) < std::tie(b.stamp_ns, b.kind);
  });

  const fs::path out_dir(options.out_dir);
  std::error_code ec;
  fs::create_directories(out_dir / "points", ec);
  if (ec) return error(StatusCode::kIoError, (out_dir / "points").string() + ": " + ec.message());
  std::string frames_csv = frames_csv_header();
  Status write_status = Status::ok();
  auto consume = [&](std::vector<SyncedFrame>&& frames) {
    for (const SyncedFrame& f : frames) {
      frames_csv += frames_csv_row(f);
      ++result.frames_written;
      if (options.write_points && (f.flags & kSyncRadarLess) == 0 && write_status.is_ok()) {
        write_status =
            write_text(out_dir / "points" / (dataset::frame_file_stem(f.frame) + ".csv"), points_csv(f));
      }
    }
  };
  for (const Event& e : events) {
    switch (e.kind) {
      case kCam: {
        CameraFrameMeta meta;
        meta.sequence = options.sequence;
        meta.frame = static_cast<std::uint32_t>(e.index + 1);
        meta.stamp_ns = e.stamp_ns;
        meta.camera_seq = e.index;
        sync.push_camera(meta);
        break;
      }
      case kRadarScan:
        sync.push_radar(std::move(scans[e.index]));
        break;
      case kGpsFix:
        sync.push_gps(fixes[e.index]);
        break;
      default:
        sync.push_imu(imu[e.index]);
        break;
    }
    consume(sync.poll(0, true));
  }
  for (const Stream s : {Stream::kRadar, Stream::kGps, Stream::kImu})
    sync.mark_end_of_stream(s);
  consume(sync.poll(0, true));
  consume(sync.flush());
  USVT_RETURN_IF_ERROR(write_status);

  result.counters = sync.counters();
  result.bad_rows = report.bad_rows();
  result.messages = report.messages();
  USVT_RETURN_IF_ERROR(write_text(out_dir / "frames.csv", frames_csv));
  USVT_RETURN_IF_ERROR(write_text(out_dir / "counters.yaml", counters_yaml(result.counters, result)));
  return result;
}

}  // namespace usvt::sync
