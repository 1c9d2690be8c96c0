// usvt-track: runs a tracker of usvt::track. Offline mode reads a MOT det.txt (and, for RCM, the sequence's
// radar CSVs with --radar-dir/--calib) and writes MOT result rows (frame,id,x,y,w,h,score,class,-1,-1);
// without --det it is the DDS process.

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dds_node.hpp"
#include "det_file.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/classes.hpp"
#include "usvt/pipeline/offline_radar.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/track/tracker.hpp"

namespace {

struct OfflineOptions {
  std::string det_path;
  std::string out_path;
  std::string tracker = "bytetrack";
  std::string preset = "usvtrack";
  std::string config_path;
  std::string radar_dir;
  std::string calib_path;
  std::string timestamps_path;
  std::string gps_path;
  std::string imu_path;
  std::string cluster_config_path;
  std::string sync_config_path;
  double frame_rate_hz = 30.0;
  std::uint32_t image_width_px = 0;
  std::uint32_t image_height_px = 0;
  bool rcm = false;
  bool fusion = false;
  bool per_class = false;
  bool no_per_class = false;
  bool detector_order =
      false;             // each frame's detections by descending score (stable), as usvt-detect publishes
  int class_column = 0;  // 1-based field holding a class id, 0: every detection is class 0
  double min_score = -1.0;
};

// Logs what reading the det.txt found; false (nothing to track) when no row is usable.
bool report_det(const usvt::track::DetFile& dets, const std::string& path) {
  constexpr std::size_t kShown = 20;
  auto& log = usvt::log::get();
  for (std::size_t i = 0; i < dets.problems.size() && i < kShown; ++i)
    log.error("{}; row refused", dets.problems[i]);
  if (dets.refused > kShown) log.error("{}: {} more rows refused", path, dets.refused - kShown);
  if (dets.duplicates > 0) {
    log.warn("{}: {} exact duplicate rows (first: {}); tracked as given, each one a detection", path,
             dets.duplicates, dets.first_duplicate);
  }
  if (dets.rows > 0) return true;
  log.error("{}: no detection rows{}: nothing to track", path,
            dets.refused > 0 ? " usable (" + std::to_string(dets.refused) + " refused)" : " (empty file)");
  return false;
}

int run_offline(const OfflineOptions& opt) {
  auto& log = usvt::log::get();
  usvt::track::TrackerConfig config;
  if (!opt.config_path.empty()) {
    auto reader = usvt::config::ConfigReader::from_file(opt.config_path);
    if (!reader) {
      log.error("{}", reader.status().to_string());
      return usvt::runtime::kExitUsage;
    }
    config = usvt::track::load_tracker_config(*reader, "track");
    if (const usvt::Status s = reader->finish(); !s.is_ok()) {
      log.error("{}", s.to_string());
      return usvt::runtime::kExitUsage;
    }
  } else {
    const auto kind = usvt::track::tracker_kind_from_string(opt.tracker);
    const auto preset = usvt::track::preset_from_string(opt.preset);
    if (!kind) {
      log.error("--tracker: unknown tracker '{}' (bytetrack, ocsort, botsort, hybridsort)", opt.tracker);
      return usvt::runtime::kExitUsage;
    }
    if (!preset) {
      log.error("--preset: unknown preset '{}' (usvtrack, reference)", opt.preset);
      return usvt::runtime::kExitUsage;
    }
    config = usvt::track::make_preset(*kind, *preset);
  }
  if (opt.rcm) config.rcm.enabled = true;
  if (opt.fusion) {
    config.rcm.enabled = true;
    config.fusion.enabled = true;
  }
  if (opt.per_class) config.per_class = true;
  if (opt.no_per_class) config.per_class = false;
  if (opt.radar_dir.empty() != opt.calib_path.empty()) {
    log.error("--radar-dir and --calib go together");
    return usvt::runtime::kExitUsage;
  }
  if (config.rcm.enabled && opt.radar_dir.empty())
    log.warn("--rcm without radar input: every pair uses the missing-radar distance");
  if (config.fusion.enabled && opt.radar_dir.empty())
    log.warn("--fusion without radar input: the tracks are the camera-only ones");

  auto tracker = usvt::track::make_tracker(config);
  if (!tracker) {
    log.error("{}", tracker.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  auto dets = usvt::track::read_det_file(opt.det_path, opt.class_column);
  if (!dets) {
    log.error("{}", dets.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  if (!report_det(*dets, opt.det_path)) return usvt::runtime::kExitFailure;
  std::unique_ptr<usvt::pipeline::OfflineRadar> radar;
  if (!opt.radar_dir.empty()) {
    usvt::pipeline::OfflineRadarOptions radar_options;
    radar_options.radar_dir = opt.radar_dir;
    radar_options.calib_path = opt.calib_path;
    radar_options.timestamps_path = opt.timestamps_path;
    radar_options.gps_path = opt.gps_path;
    radar_options.imu_path = opt.imu_path;
    radar_options.frames = dets->last_frame;
    radar_options.frame_rate_hz = opt.frame_rate_hz;
    radar_options.image_width_px = opt.image_width_px;
    radar_options.image_height_px = opt.image_height_px;
    if (const usvt::Status s = usvt::pipeline::load_offline_radar_config(
            opt.sync_config_path, opt.cluster_config_path, radar_options);
        !s.is_ok()) {
      log.error("{}", s.to_string());
      return usvt::runtime::kExitUsage;
    }
    auto opened = usvt::pipeline::OfflineRadar::open(radar_options);
    if (!opened) {
      log.error("{}", opened.status().to_string());
      return usvt::runtime::kExitUsage;
    }
    radar = std::move(*opened);
  }
  std::FILE* out = std::fopen(opt.out_path.c_str(), "w");
  if (out == nullptr) {
    log.error("cannot write '{}': {}", opt.out_path, std::strerror(errno));
    return usvt::runtime::kExitUsage;
  }
  std::size_t rows = 0;
  int write_errno = 0;  // the first failed write, flush or close
  for (std::uint32_t frame = 1; frame <= dets->last_frame; ++frame) {
    usvt::track::FrameInput input;
    input.frame = frame;
    auto it = dets->frames.find(frame);
    if (it != dets->frames.end()) {
      for (const auto& d : it->second)
        if (d.score > opt.min_score) input.detections.push_back(d);
    }
    if (opt.detector_order) {
      std::stable_sort(input.detections.begin(), input.detections.end(),
                       [](const usvt::Detection& a, const usvt::Detection& b) { return a.score > b.score; });
    }
    if (radar) radar->fill(input);
    for (const usvt::TrackOutput& t : (*tracker)->update(input)) {
      const int n = std::fprintf(
          out, "%u,%llu,%.6f,%.6f,%.6f,%.6f,%.6f,%d,-1,-1\n", frame, static_cast<unsigned long long>(t.id),
          t.box.left, t.box.top, t.box.width, t.box.height, t.score,
          usvt::dataset::class_to_file(t.class_id, usvt::dataset::ClassNumbering::kOneBased));
      if (n < 0 && write_errno == 0) write_errno = errno != 0 ? errno : EIO;
      ++rows;
    }
  }
  if (std::fflush(out) != 0 && write_errno == 0) write_errno = errno;
  if (std::ferror(out) != 0 && write_errno == 0) write_errno = EIO;
  if (std::fclose(out) != 0 && write_errno == 0) write_errno = errno;
  if (write_errno != 0) {
    log.error("error while writing '{}': {}", opt.out_path, std::strerror(write_errno));
    return usvt::runtime::kExitUsage;
  }
  const auto& st = (*tracker)->stats();
  log.info(
      "{}: {} detection rows ({} refused, {} duplicates), {} frames, {} track rows, {} tracks, {} invalid "
      "boxes dropped",
      usvt::track::to_string(config.kind), dets->rows, dets->refused, dets->duplicates, dets->last_frame,
      rows, st.tracks_created, st.invalid_detections);
  if (radar) {
    const auto& rc = radar->counters();
    log.info("radar: {} files ({} unreadable, {} bad rows), {} radar-less frames, {} clusters",
             rc.radar_files, rc.bad_files, rc.bad_rows, rc.radar_less_frames, rc.clusters);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-track")) return 0;
  // Offline mode over a det.txt when --det is given; otherwise the DDS process.
  const bool help = usvt::cli::help_requested(argc, argv);
  if (!help && !usvt::cli::has_option(argc, argv, {"--det"})) return usvt::track::run_dds_node(argc, argv);
  CLI::App app{
      "usvt-track: multi-object tracking (ByteTrack, OC-SORT, BoT-SORT, Hybrid-SORT) with optional RCM"};
  OfflineOptions opt;
  std::string log_level = "info";
  app.add_option("--det", opt.det_path, "MOT det.txt (frame,-1,x,y,w,h,conf,...)")->required();
  app.add_option("--out", opt.out_path, "MOT result rows to write")->required();
  app.add_option("--tracker", opt.tracker, "bytetrack | ocsort | botsort | hybridsort");
  app.add_option("--preset", opt.preset, "usvtrack | reference");
  app.add_option("--config", opt.config_path, "YAML with a 'track:' section (overrides --tracker/--preset)");
  app.add_option("--radar-dir", opt.radar_dir, "radar CSVs of the sequence (radar/<seq>/NNNNNN.csv)");
  app.add_option("--calib", opt.calib_path,
                 "calibration for --radar-dir (calib/<seq>.yaml or a WaterScenes .txt)");
  app.add_option("--timestamps", opt.timestamps_path,
                 "camera stamps (img1/timestamps.csv); default: derived at --frame-rate from the first scan");
  app.add_option("--gps", opt.gps_path, "GPS fixes (gps/<seq>.csv): ego pose for fusion's world-frame state");
  app.add_option("--imu", opt.imu_path, "IMU samples (imu/<seq>.csv), with --gps");
  app.add_option("--frame-rate", opt.frame_rate_hz, "camera frame rate for derived stamps [Hz]");
  app.add_option("--image-width", opt.image_width_px, "image width for a .txt calibration [px]");
  app.add_option("--image-height", opt.image_height_px, "image height for a .txt calibration [px]");
  app.add_option("--sync-config", opt.sync_config_path, "YAML with a 'sync:' section (pairing, projection)");
  app.add_option("--cluster-config", opt.cluster_config_path, "YAML with a 'cluster:' section");
  app.add_flag("--rcm", opt.rcm, "use RCM for the second association");
  app.add_flag("--fusion", opt.fusion, "RCM and radar-camera fusion (docs/fusion.md): needs --radar-dir");
  app.add_flag("--per-class", opt.per_class, "track each class separately");
  app.add_flag("--no-per-class", opt.no_per_class, "track all classes together");
  app.add_flag(
      "--detector-order", opt.detector_order,
      "give each frame's detections by descending score, the order usvt-detect publishes (as usvt-run); "
      "default: file order, as the reference trackers read det.txt");
  app.add_option(
      "--class-column", opt.class_column,
      "1-based det.txt field holding the class id (0: the 11th field when present, one-based; else class 0)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error");
  if (help) {
    return usvt::cli::print_two_mode_help(app, argv, "--det",
                                          [&] { return usvt::track::run_dds_node(argc, argv); });
  }
  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-track", log_level);
  return run_offline(opt);
}
