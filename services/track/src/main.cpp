// usvt-track: runs a tracker of usvt::track. Offline mode reads a MOT det.txt (and, for RCM, the sequence's
// radar CSVs with --radar-dir/--calib) and writes MOT result rows (frame,id,x,y,w,h,score,class,-1,-1);
// without --det it is the DDS process.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dds_node.hpp"
#include "usvt/cluster/cluster_config.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/classes.hpp"
#include "usvt/sync/sync_config.hpp"
#include "usvt/track/offline_radar.hpp"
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

struct DetFile {
  std::map<std::uint32_t, std::vector<usvt::Detection>> frames;
  std::uint32_t last_frame = 0;
  std::size_t rows = 0;
  std::size_t skipped = 0;
};

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream ss(line);
  while (std::getline(ss, field, ','))
    fields.push_back(field);
  return fields;
}

bool parse_double(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return false;
  while (*end == ' ' || *end == '\t' || *end == '\r')
    ++end;
  return *end == '\0' && std::isfinite(out);
}

usvt::Expected<DetFile> read_det(const std::string& path, int class_column) {
  std::ifstream in(path);
  if (!in) return usvt::error(usvt::StatusCode::kNotFound, "cannot open detections '" + path + "'");
  DetFile file;
  std::string line;
  std::size_t line_no = 0;
  auto& log = usvt::log::get();
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#')
      continue;
    const std::vector<std::string> f = split_fields(line);
    double v[7] = {};
    bool ok = f.size() >= 7;
    for (std::size_t k = 0; ok && k < 7; ++k)
      ok = parse_double(f[k], v[k]);
    double cls = 0.0;
    if (ok && class_column > 0) {
      ok = static_cast<std::size_t>(class_column) <= f.size() &&
           parse_double(f[static_cast<std::size_t>(class_column - 1)], cls);
    } else if (ok && f.size() > 10) {
      // The det.txt class field (11th, one-based ship 1 / boat 2 / vessel 3, -1 none).
      double file_class = -1.0;
      ok = parse_double(f[10], file_class) &&
           (file_class == -1.0 || file_class == 1.0 || file_class == 2.0 || file_class == 3.0);
      if (file_class >= 1.0) cls = file_class - 1.0;
    }
    if (!ok || v[0] < 1.0 || v[0] != std::floor(v[0])) {
      ++file.skipped;
      log.warn("{}:{}: skipped detection row (need frame>=1,id,x,y,w,h,conf{} as numbers)", path, line_no,
               class_column > 0 ? " and the class column" : ", an 11th field a class 1-3 or -1");
      continue;
    }
    usvt::Detection d;
    d.box = {v[2], v[3], v[4], v[5]};
    d.score = v[6];
    d.class_id = static_cast<int>(cls);
    const auto frame = static_cast<std::uint32_t>(v[0]);
    file.frames[frame].push_back(d);
    file.last_frame = std::max(file.last_frame, frame);
    ++file.rows;
  }
  return file;
}

// Reads a YAML file's section with `load` (unknown and bad keys named); an empty path keeps the defaults.
template <typename Load>
bool load_section(const std::string& path, Load&& load) {
  if (path.empty()) return true;
  auto& log = usvt::log::get();
  auto reader = usvt::config::ConfigReader::from_file(path);
  if (!reader) {
    log.error("{}", reader.status().to_string());
    return false;
  }
  usvt::Status status = load(*reader);
  if (status.is_ok()) status = reader->finish();
  if (!status.is_ok()) {
    log.error("{}", status.to_string());
    return false;
  }
  return true;
}

int run_offline(const OfflineOptions& opt) {
  auto& log = usvt::log::get();
  usvt::track::TrackerConfig config;
  if (!opt.config_path.empty()) {
    auto reader = usvt::config::ConfigReader::from_file(opt.config_path);
    if (!reader) {
      log.error("{}", reader.status().to_string());
      return 2;
    }
    config = usvt::track::load_tracker_config(*reader, "track");
    if (const usvt::Status s = reader->finish(); !s.is_ok()) {
      log.error("{}", s.to_string());
      return 2;
    }
  } else {
    const auto kind = usvt::track::tracker_kind_from_string(opt.tracker);
    const auto preset = usvt::track::preset_from_string(opt.preset);
    if (!kind) {
      log.error("--tracker: unknown tracker '{}' (bytetrack, ocsort, botsort, hybridsort)", opt.tracker);
      return 2;
    }
    if (!preset) {
      log.error("--preset: unknown preset '{}' (usvtrack, reference)", opt.preset);
      return 2;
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
    return 2;
  }
  if (config.rcm.enabled && opt.radar_dir.empty())
    log.warn("--rcm without radar input: every pair uses the missing-radar distance");
  if (config.fusion.enabled && opt.radar_dir.empty())
    log.warn("--fusion without radar input: the tracks are the camera-only ones");

  auto tracker = usvt::track::make_tracker(config);
  if (!tracker) {
    log.error("{}", tracker.status().to_string());
    return 2;
  }
  auto dets = read_det(opt.det_path, opt.class_column);
  if (!dets) {
    log.error("{}", dets.status().to_string());
    return 2;
  }
  std::unique_ptr<usvt::track::OfflineRadar> radar;
  if (!opt.radar_dir.empty()) {
    usvt::track::OfflineRadarOptions radar_options;
    radar_options.radar_dir = opt.radar_dir;
    radar_options.calib_path = opt.calib_path;
    radar_options.timestamps_path = opt.timestamps_path;
    radar_options.frames = dets->last_frame;
    radar_options.frame_rate_hz = opt.frame_rate_hz;
    radar_options.image_width_px = opt.image_width_px;
    radar_options.image_height_px = opt.image_height_px;
    if (!load_section(opt.sync_config_path,
                      [&](usvt::config::ConfigReader& r) {
                        radar_options.sync = usvt::sync::read_sync_config(r, "sync");
                        r.accept_subtree("sync.calibration");
                        return usvt::Status::ok();
                      }) ||
        !load_section(opt.cluster_config_path, [&](usvt::config::ConfigReader& r) {
          auto cluster = usvt::cluster::load_cluster_config(r, "cluster");
          if (!cluster) return cluster.status();
          radar_options.cluster = *cluster;
          return usvt::Status::ok();
        })) {
      return 2;
    }
    auto opened = usvt::track::OfflineRadar::open(radar_options);
    if (!opened) {
      log.error("{}", opened.status().to_string());
      return 2;
    }
    radar = std::move(*opened);
  }
  std::FILE* out = std::fopen(opt.out_path.c_str(), "w");
  if (out == nullptr) {
    log.error("cannot write '{}'", opt.out_path);
    return 2;
  }
  std::size_t rows = 0;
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
      std::fprintf(out, "%u,%llu,%.6f,%.6f,%.6f,%.6f,%.6f,%d,-1,-1\n", frame,
                   static_cast<unsigned long long>(t.id), t.box.left, t.box.top, t.box.width, t.box.height,
                   t.score,
                   usvt::dataset::class_to_file(t.class_id, usvt::dataset::ClassNumbering::kOneBased));
      ++rows;
    }
  }
  const bool write_ok = std::fclose(out) == 0;
  if (!write_ok) {
    log.error("error while writing '{}'", opt.out_path);
    return 2;
  }
  const auto& st = (*tracker)->stats();
  log.info(
      "{}: {} detection rows ({} skipped), {} frames, {} track rows, {} tracks, {} invalid boxes dropped",
      usvt::track::to_string(config.kind), dets->rows, dets->skipped, dets->last_frame, rows,
      st.tracks_created, st.invalid_detections);
  if (radar) {
    const auto& rc = radar->counters();
    log.info("radar: {} files ({} unreadable, {} bad rows), {} radar-less frames, {} clusters",
             rc.radar_files, rc.bad_files, rc.bad_rows, rc.radar_less_frames, rc.clusters);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Offline mode over a det.txt when --det is given; otherwise the DDS process.
  if (!usvt::cli::has_option(argc, argv, {"--det"})) return usvt::track::run_dds_node(argc, argv);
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
  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-track", log_level);
  return run_offline(opt);
}
