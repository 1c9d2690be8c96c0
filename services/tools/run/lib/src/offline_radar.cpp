#include "usvt/pipeline/offline_radar.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/sync/synchronizer.hpp"

namespace usvt::pipeline {
namespace {

namespace fs = std::filesystem;

Expected<Calibration> read_calibration(const OfflineRadarOptions& options) {
  const std::string& path = options.calib_path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return error(StatusCode::kNotFound, "--calib: no file '" + path + "'");
  const std::string ext = fs::path(path).extension().string();
  Expected<Calibration> calib = ext == ".yaml" || ext == ".yml" ? dataset::read_calibration_yaml(path)
                                                                : dataset::read_calibration_txt(path);
  if (!calib) return calib.status();
  if (calib->image_width_px == 0 || calib->image_height_px == 0) {
    calib->image_width_px = options.image_width_px;
    calib->image_height_px = options.image_height_px;
  }
  return calib;
}

// Reads a YAML file's section with `load` (unknown and bad keys named); an empty path keeps the defaults.
template <typename Load>
Status load_section(const std::string& path, Load&& load) {
  if (path.empty()) return Status::ok();
  auto reader = config::ConfigReader::from_file(path);
  if (!reader) return reader.status();
  USVT_RETURN_IF_ERROR(load(*reader));
  return reader->finish();
}

}  // namespace

Status load_offline_radar_config(const std::string& sync_config_path, const std::string& cluster_config_path,
                                 OfflineRadarOptions& options) {
  USVT_RETURN_IF_ERROR(load_section(sync_config_path, [&](config::ConfigReader& r) {
    options.sync = sync::read_sync_config(r, "sync");
    r.accept_subtree("sync.calibration");
    return Status::ok();
  }));
  return load_section(cluster_config_path, [&](config::ConfigReader& r) {
    auto cluster = cluster::load_cluster_config(r, "cluster");
    if (!cluster) return cluster.status();
    options.cluster = *cluster;
    return Status::ok();
  });
}

Expected<std::unique_ptr<OfflineRadar>> OfflineRadar::open(const OfflineRadarOptions& options) {
  auto& log = log::get();
  std::error_code ec;
  if (!fs::is_directory(options.radar_dir, ec))
    return error(StatusCode::kNotFound, "--radar-dir: no directory '" + options.radar_dir + "'");
  if (!options.timestamps_path.empty() && !fs::is_regular_file(options.timestamps_path, ec))
    return error(StatusCode::kNotFound, "--timestamps: no file '" + options.timestamps_path + "'");
  if (!(options.frame_rate_hz > 0.0) || !std::isfinite(options.frame_rate_hz))
    return error(StatusCode::kInvalidArgument, "frame rate must be > 0");
  auto calib = read_calibration(options);
  if (!calib) return calib.status();

  std::unique_ptr<OfflineRadar> radar(new OfflineRadar(options.cluster));
  dataset::SequencePaths paths;
  paths.radar_dir = options.radar_dir;
  dataset::ParseReport report;
  std::vector<RadarScan> scans;
  for (const std::uint32_t frame : dataset::radar_frames(paths)) {
    ++radar->counters_.radar_files;
    auto scan = dataset::read_radar_csv(paths.radar(frame), {}, &report);
    if (!scan) {
      ++radar->counters_.bad_files;
      log.warn("radar scan skipped: {}", scan.status().to_string());
      continue;
    }
    scan->frame = frame;
    scans.push_back(std::move(*scan));
  }
  radar->counters_.bad_rows = report.bad_rows();

  // Camera stamps as the replay makes them.
  dataset::SeqInfo info;
  info.frame_rate_hz = options.frame_rate_hz;
  info.seq_length = options.frames;
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / options.frame_rate_hz));
  std::int64_t start_ns = 0;
  if (!scans.empty() && scans.front().stamp_ns != 0)
    start_ns = scans.front().stamp_ns - static_cast<std::int64_t>(scans.front().frame - 1) * period_ns;
  if (!options.timestamps_path.empty()) {  // the dataset reader takes <sequence_dir>/<im_dir>/timestamps.csv
    const fs::path file(options.timestamps_path);
    if (file.filename() != "timestamps.csv")
      return error(StatusCode::kInvalidArgument,
                   "--timestamps: '" + options.timestamps_path + "' must be an img1/timestamps.csv");
    paths.sequence_dir = file.parent_path().empty() ? "." : file.parent_path().string();
    info.im_dir = ".";
  }
  auto stamps = dataset::camera_timestamps(paths, info, start_ns, &report);
  if (!stamps) return stamps.status();
  for (RadarScan& scan : scans)
    if (scan.stamp_ns == 0 && scan.frame >= 1 && scan.frame <= stamps->size())
      scan.stamp_ns = (*stamps)[scan.frame - 1];
  std::stable_sort(scans.begin(), scans.end(),
                   [](const RadarScan& a, const RadarScan& b) { return a.stamp_ns < b.stamp_ns; });

  std::vector<GpsFix> gps;
  std::vector<ImuSample> imu;
  if (!options.gps_path.empty()) {
    auto read = dataset::read_gps_csv(options.gps_path, &report);
    if (!read) return read.status();
    gps = std::move(*read);
  }
  if (!options.imu_path.empty()) {
    auto read = dataset::read_imu_csv(options.imu_path, &report);
    if (!read) return read.status();
    imu = std::move(*read);
  }
  radar->counters_.bad_rows = report.bad_rows();

  // The lockstep synchronizer of usvt-run, all inputs at once (its outcome does not depend on the order in
  // which the streams interleave).
  sync::Synchronizer synchronizer(options.sync);
  synchronizer.set_expected_streams(!scans.empty(), !gps.empty(), !imu.empty());
  for (const GpsFix& fix : gps)
    synchronizer.push_gps(fix);
  for (const ImuSample& sample : imu)
    synchronizer.push_imu(sample);
  if (!scans.empty()) USVT_RETURN_IF_ERROR(synchronizer.set_calibration(*calib));
  std::vector<SyncedFrame> synced;
  const auto take = [&](std::vector<SyncedFrame> released) {
    for (auto& f : released)
      synced.push_back(std::move(f));
  };
  for (std::uint32_t frame = 1; frame <= stamps->size(); ++frame) {
    synchronizer.push_camera({"offline", frame, (*stamps)[frame - 1], frame, 0});
    take(synchronizer.poll(0, true));
  }
  for (RadarScan& scan : scans) {
    synchronizer.push_radar(std::move(scan));
    take(synchronizer.poll(0, true));
  }
  for (auto stream : {sync::Stream::kCamera, sync::Stream::kRadar, sync::Stream::kGps, sync::Stream::kImu})
    synchronizer.mark_end_of_stream(stream);
  take(synchronizer.poll(0, true));
  take(synchronizer.flush());
  for (auto& f : synced) {
    const std::uint32_t frame = f.frame;
    radar->frames_[frame] = std::move(f);
  }
  return radar;
}

void OfflineRadar::fill(track::FrameInput& input) {
  const auto it = frames_.find(input.frame);
  if (it == frames_.end()) return;
  SyncedFrame& synced = it->second;
  input.stamp_ns = synced.stamp_ns;
  input.ego = synced.ego;
  if ((synced.flags & kSyncRadarLess) != 0) {
    ++counters_.radar_less_frames;
  } else {
    FrameClusters clusters = clusterer_.process(synced);
    input.radar_available = !clusters.radar_less;
    input.clusters = std::move(clusters.clusters);
    counters_.clusters += input.clusters.size();
  }
  frames_.erase(frames_.begin(), std::next(it));
}

}  // namespace usvt::pipeline
