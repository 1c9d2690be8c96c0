// usvt-viz: renders a sequence in the USVTrack layout with ground truth or tracks (boxes with ids and
// classes), radar points projected into the image (colour = range, radius = power), optionally a second
// tracker side by side and a bird's-eye view of radar clusters and tracks; to PNG frames and/or a video.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/cluster/clusterer.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/track_radar_csv.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/viz/radar_uv.hpp"
#include "usvt/viz/render.hpp"

namespace {

using BoxesByFrame = std::map<std::uint32_t, std::vector<usvt::viz::VizBox>>;

usvt::Expected<BoxesByFrame> load_tracks(const std::string& path, usvt::dataset::ParseReport& report) {
  auto file = usvt::dataset::read_tracks(path, usvt::dataset::ClassNumbering::kAuto, &report);
  if (!file) return file.status();
  BoxesByFrame out;
  for (const auto& r : file->rows)
    out[r.frame].push_back({r.box, r.id, r.class_id});
  return out;
}

usvt::Expected<BoxesByFrame> load_gt(const std::string& path, usvt::dataset::ParseReport& report) {
  auto file = usvt::dataset::read_gt(path, usvt::dataset::ClassNumbering::kAuto, &report);
  if (!file) return file.status();
  BoxesByFrame out;
  for (const auto& r : file->rows) {
    if (r.active) out[r.frame].push_back({r.box, r.id, r.class_id});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-viz")) return 0;
  CLI::App app{"usvt-viz: draw a sequence with gt or tracks, radar points and a bird's-eye view"};
  std::string root, sequence, tracks_path, tracks2_path, label = "tracks", label2 = "tracks 2", out_dir,
                                                         video;
  std::string config_dir = "deploy/config", log_level = "warn";
  std::uint32_t from = 1, to = 0, step = 1;
  double scale = 0.5, fps = 0.0;
  bool bev = false, no_radar = false, gt_too = false;
  app.add_option("--dataset", root, "dataset root")->required();
  app.add_option("--seq", sequence, "sequence name")->required();
  app.add_option("--tracks", tracks_path, "MOT tracks file (default: draw the ground truth)");
  app.add_option("--tracks2", tracks2_path, "second tracks file: drawn side by side");
  std::string track_radar_path;
  app.add_option("--track-radar", track_radar_path,
                 "usvt-run's <seq>.radar.csv: --bev places the tracks where the tracker puts them (default: "
                 "the file next to --tracks, if there is one)");
  app.add_option("--label", label, "caption of the first panel")->capture_default_str();
  app.add_option("--label2", label2, "caption of the second panel")->capture_default_str();
  app.add_flag("--gt", gt_too, "with --tracks: draw the ground truth panel next to it");
  app.add_option("--from", from, "first frame")->capture_default_str();
  app.add_option("--to", to, "last frame (0: the sequence's last)");
  app.add_option("--step", step, "every n-th frame")->capture_default_str();
  app.add_option("--scale", scale, "image scale")->capture_default_str();
  app.add_option("--out", out_dir, "folder for NNNNNN.png frames");
  app.add_option("--video", video, "video file (.mp4; falls back to MJPG .avi)");
  app.add_option("--fps", fps, "video frame rate (0: the sequence's / step)");
  app.add_flag("--bev", bev, "append a bird's-eye view of radar points, clusters and tracks");
  app.add_flag("--no-radar", no_radar, "do not draw radar points");
  app.add_option("--config-dir", config_dir, "folder with cluster.yaml (for the bird's-eye clusters)")
      ->capture_default_str();
  app.add_option("--log-level", log_level)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  auto& logger = *usvt::log::init("usvt-viz", log_level);
  if (out_dir.empty() && video.empty()) {
    logger.error("nothing to write: give --out and/or --video");
    return usvt::runtime::kExitUsage;
  }
  if (step < 1 || scale <= 0.0 || scale > 4.0) {
    logger.error("--step must be >= 1 and --scale in (0, 4]");
    return usvt::runtime::kExitUsage;
  }

  auto dataset = usvt::dataset::Dataset::open(root);
  if (!dataset) {
    logger.error("{}", dataset.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  auto paths = dataset->sequence(sequence);
  if (!paths) {
    logger.error("{}", paths.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  auto info = usvt::dataset::read_seqinfo(paths->seqinfo);
  if (!info) {
    logger.error("{}", info.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  std::vector<std::pair<std::string, BoxesByFrame>> panels;
  usvt::dataset::ParseReport parse_report;  // rows skipped in the gt/tracks files, counted as problems
  const auto add_panel = [&](const std::string& caption, usvt::Expected<BoxesByFrame> boxes) {
    if (!boxes) {
      logger.error("{}", boxes.status().to_string());
      return false;
    }
    panels.emplace_back(caption, std::move(*boxes));
    return true;
  };
  if (tracks_path.empty() || gt_too) {
    if (!add_panel("ground truth", load_gt(paths->gt, parse_report))) return usvt::runtime::kExitUsage;
  }
  if (!tracks_path.empty() && !add_panel(label, load_tracks(tracks_path, parse_report)))
    return usvt::runtime::kExitUsage;
  if (!tracks2_path.empty() && !add_panel(label2, load_tracks(tracks2_path, parse_report)))
    return usvt::runtime::kExitUsage;

  if (parse_report.bad_rows() > 0) logger.warn("skipped rows: {}", parse_report.summary());

  // The tracks' own radar positions for the BEV (fusion mode of usvt-run), by frame.
  std::map<std::uint32_t, std::vector<usvt::dataset::TrackRadarRow>> track_radar;
  if (bev && track_radar_path.empty() && !tracks_path.empty()) {
    std::filesystem::path beside(tracks_path);
    beside.replace_extension(".radar.csv");
    if (std::filesystem::exists(beside)) track_radar_path = beside.string();
  }
  if (bev && !track_radar_path.empty()) {
    auto rows = usvt::dataset::read_track_radar_csv(track_radar_path);
    if (!rows) {
      logger.error("{}", rows.status().to_string());
      return usvt::runtime::kExitUsage;
    }
    for (auto& r : *rows)
      track_radar[r.frame].push_back(r);
    logger.info("BEV: tracks placed by {} ({} rows)", track_radar_path, rows->size());
  }

  usvt::cluster::ClusterConfig cluster_config;
  if (bev) {
    auto reader = usvt::config::ConfigReader::from_file(config_dir + "/cluster.yaml");
    if (!reader) {
      logger.error("{}", reader.status().to_string());
      return usvt::runtime::kExitUsage;
    }
    auto loaded = usvt::cluster::load_cluster_config(*reader, "cluster");
    if (!loaded) {
      logger.error("{}", loaded.status().to_string());
      return usvt::runtime::kExitUsage;
    }
    if (auto s = reader->finish(); !s.is_ok()) {
      logger.error("{}", s.to_string());
      return usvt::runtime::kExitUsage;
    }
    cluster_config = *loaded;
  }
  usvt::cluster::Clusterer clusterer(cluster_config);
  const auto radar_frames = usvt::dataset::radar_frames(*paths);

  if (to == 0 || to > info->seq_length) to = info->seq_length;
  if (!out_dir.empty()) std::filesystem::create_directories(out_dir);
  usvt::viz::VideoSink sink;
  bool sink_open = false;
  const usvt::viz::RenderStyle style;
  int written = 0;
  auto failures = static_cast<int>(parse_report.bad_rows());
  usvt::viz::UvFill uv_fill;  // where the drawn radar points' image positions came from
  for (std::uint32_t f = from; f <= to; f += step) {
    const std::string image_path = paths->image_in(*info, f);
    cv::Mat full = cv::imread(image_path, cv::IMREAD_COLOR);
    if (full.empty()) {
      logger.warn("{}: cannot read the image, frame skipped", image_path);
      ++failures;
      continue;
    }
    cv::Mat base;
    cv::resize(full, base, cv::Size(), scale, scale, cv::INTER_AREA);
    // The scan of this frame, else the latest one before it (radar runs at half the camera rate).
    std::vector<usvt::RadarPoint> points;
    const auto it = std::upper_bound(radar_frames.begin(), radar_frames.end(), f);
    if (it != radar_frames.begin() && f - *(it - 1) <= 2) {
      auto scan = usvt::dataset::read_radar_csv(paths->radar(*(it - 1)));
      if (scan) {
        points = std::move(scan->points);
        // A CSV without u, v (raw sensor output): project with the sequence's calibration, as usvt-sync does.
        const bool any_without_uv = std::any_of(points.begin(), points.end(), [](const usvt::RadarPoint& p) {
          return (p.flags & usvt::kPointHasUv) == 0;
        });
        if (!no_radar && any_without_uv) {
          auto camera = usvt::viz::sequence_camera(*paths, *info, *(it - 1));
          const usvt::viz::UvFill fill = usvt::viz::fill_missing_uv(
              points, camera ? &*camera : nullptr, camera ? std::string() : camera.status().message());
          if (fill.no_calibration > 0) {
            if (uv_fill.no_calibration == 0)
              logger.warn("radar points without u,v not drawn: {}", fill.calibration_problem);
            ++failures;
          }
          uv_fill.add(fill);
        } else if (!no_radar) {
          uv_fill.add(usvt::viz::fill_missing_uv(points, nullptr));
        }
      } else {
        logger.warn("{}", scan.status().to_string());
        ++failures;
      }
    }
    cv::Mat composed;
    for (const auto& [caption, boxes] : panels) {
      cv::Mat panel = base.clone();
      if (!no_radar) usvt::viz::draw_radar_points(panel, points, style, scale);
      const auto found = boxes.find(f);
      if (found != boxes.end()) usvt::viz::draw_boxes(panel, found->second, style, scale);
      usvt::viz::draw_caption(panel, caption + "  frame " + std::to_string(f));
      composed = composed.empty() ? panel : usvt::viz::side_by_side(composed, panel);
    }
    if (bev) {
      const auto clusters = clusterer.cluster_points(points);
      const auto found = panels.back().second.find(f);
      const std::vector<usvt::viz::VizBox> none;
      const auto& frame_boxes = found != panels.back().second.end() ? found->second : none;
      const auto by_radar = track_radar.find(f);
      const auto placed = track_radar.empty() ? usvt::viz::place_tracks(frame_boxes, clusters.clusters)
                          : by_radar != track_radar.end()
                              ? usvt::viz::place_tracks_by_radar(frame_boxes, by_radar->second)
                              : std::vector<usvt::viz::BevTrack>{};
      usvt::viz::BevStyle bev_style;
      bev_style.height_px = bev_style.width_px = base.rows;
      cv::Mat view = usvt::viz::render_bev(points, clusters.labels, clusters.clusters, placed, bev_style);
      usvt::viz::draw_caption(view, "radar BEV: clusters + " + panels.back().first, 0.5);
      composed = usvt::viz::side_by_side(composed, view);
    }
    if (!out_dir.empty()) {
      const std::string png = out_dir + "/" + usvt::dataset::frame_file_stem(f) + ".png";
      if (!cv::imwrite(png, composed)) {
        logger.error("{}: cannot write", png);
        return usvt::runtime::kExitFailure;
      }
    }
    if (!video.empty()) {
      if (!sink_open) {
        const double rate = fps > 0 ? fps : info->frame_rate_hz / step;
        if (auto s = sink.open(video, rate, composed.size()); !s.is_ok()) {
          logger.error("{}", s.to_string());
          return usvt::runtime::kExitFailure;
        }
        sink_open = true;
        if (sink.fell_back()) {
          std::fprintf(stderr, "no MP4 encoder in this OpenCV build; writing Motion-JPEG to %s\n",
                       sink.path().c_str());
        }
      }
      if (auto s = sink.write(composed); !s.is_ok()) {
        logger.error("{}", s.to_string());
        return usvt::runtime::kExitFailure;
      }
    }
    ++written;
  }
  sink.close();
  std::printf("%d frame(s) rendered%s%s%s%s, %d problem(s)\n", written, out_dir.empty() ? "" : " to ",
              out_dir.c_str(), video.empty() ? "" : ", video ",
              sink_open ? (sink.path() + " (" + sink.fourcc() + ")").c_str() : "", failures);
  if (!no_radar) std::printf("radar, summed over the frames drawn: %s\n", uv_fill.summary().c_str());
  return written > 0 ? 0 : 1;
}
