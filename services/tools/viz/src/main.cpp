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
#include <optional>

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

// The command line.
struct Options {
  std::string root, sequence, tracks_path, tracks2_path, label = "tracks", label2 = "tracks 2", out_dir,
                                                         video;
  std::string track_radar_path;
  std::string config_dir = "deploy/config", log_level = "warn";
  std::uint32_t from = 1, to = 0, step = 1;  // frames; to 0: the sequence's last
  double scale = 0.5, fps = 0.0;
  bool bev = false, no_radar = false, gt_too = false;
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("--dataset", o.root, "dataset root")->required();
  app.add_option("--seq", o.sequence, "sequence name")->required();
  app.add_option("--tracks", o.tracks_path, "MOT tracks file (default: draw the ground truth)");
  app.add_option("--tracks2", o.tracks2_path, "second tracks file: drawn side by side");
  app.add_option("--track-radar", o.track_radar_path,
                 "usvt-run's <seq>.radar.csv: --bev places the tracks where the tracker puts them (default: "
                 "the file next to --tracks, if there is one)");
  app.add_option("--label", o.label, "caption of the first panel")->capture_default_str();
  app.add_option("--label2", o.label2, "caption of the second panel")->capture_default_str();
  app.add_flag("--gt", o.gt_too, "with --tracks: draw the ground truth panel next to it");
  app.add_option("--from", o.from, "first frame")->capture_default_str();
  app.add_option("--to", o.to, "last frame (0: the sequence's last)");
  app.add_option("--step", o.step, "every n-th frame")->capture_default_str();
  app.add_option("--scale", o.scale, "image scale")->capture_default_str();
  app.add_option("--out", o.out_dir, "folder for NNNNNN.png frames");
  app.add_option("--video", o.video, "video file (.mp4; falls back to MJPG .avi)");
  app.add_option("--fps", o.fps, "video frame rate (0: the sequence's / step)");
  app.add_flag("--bev", o.bev, "append a bird's-eye view of radar points, clusters and tracks");
  app.add_flag("--no-radar", o.no_radar, "do not draw radar points");
  app.add_option("--config-dir", o.config_dir, "folder with cluster.yaml (for the bird's-eye clusters)")
      ->capture_default_str();
  app.add_option("--log-level", o.log_level)->capture_default_str();
}

[[nodiscard]] bool check_options(const Options& o) {
  if (o.out_dir.empty() && o.video.empty()) {
    usvt::log::get().error("nothing to write: give --out and/or --video");
    return false;
  }
  if (o.step < 1 || o.scale <= 0.0 || o.scale > 4.0) {
    usvt::log::get().error("--step must be >= 1 and --scale in (0, 4]");
    return false;
  }
  return true;
}

// Logs a failed result's status; true when it holds a value.
template <typename T>
bool logged(const usvt::Expected<T>& result) {
  if (!result) usvt::log::get().error("{}", result.status().to_string());
  return static_cast<bool>(result);
}

// What is drawn and from where: the sequence, the panels' boxes, the tracks' radar positions and the
// clusterer for the bird's-eye view.
struct Inputs {
  usvt::dataset::SequencePaths paths;
  usvt::dataset::SeqInfo info;
  std::vector<std::pair<std::string, BoxesByFrame>> panels;  // caption, boxes
  usvt::dataset::ParseReport parse_report;  // rows skipped in the gt/tracks files, counted as problems
  // The tracks' own radar positions for the BEV (fusion mode of usvt-run), by frame.
  std::map<std::uint32_t, std::vector<usvt::dataset::TrackRadarRow>> track_radar;
  usvt::cluster::ClusterConfig cluster_config;
};

// The panels: the ground truth (without --tracks, or with --gt), --tracks, --tracks2.
[[nodiscard]] bool load_panels(const Options& o, Inputs& in) {
  const auto add_panel = [&](const std::string& caption, usvt::Expected<BoxesByFrame> boxes) {
    if (!logged(boxes)) return false;
    in.panels.emplace_back(caption, std::move(*boxes));
    return true;
  };
  if (o.tracks_path.empty() || o.gt_too) {
    if (!add_panel("ground truth", load_gt(in.paths.gt, in.parse_report))) return false;
  }
  if (!o.tracks_path.empty() && !add_panel(o.label, load_tracks(o.tracks_path, in.parse_report)))
    return false;
  if (!o.tracks2_path.empty() && !add_panel(o.label2, load_tracks(o.tracks2_path, in.parse_report)))
    return false;
  if (in.parse_report.bad_rows() > 0) usvt::log::get().warn("skipped rows: {}", in.parse_report.summary());
  return true;
}

// --bev: the tracks' radar positions (--track-radar, or the file next to --tracks) and the cluster config.
[[nodiscard]] bool load_bev_inputs(const Options& o, Inputs& in) {
  std::string track_radar_path = o.track_radar_path;
  if (track_radar_path.empty() && !o.tracks_path.empty()) {
    std::filesystem::path beside(o.tracks_path);
    beside.replace_extension(".radar.csv");
    if (std::filesystem::exists(beside)) track_radar_path = beside.string();
  }
  if (!track_radar_path.empty()) {
    auto rows = usvt::dataset::read_track_radar_csv(track_radar_path);
    if (!logged(rows)) return false;
    for (auto& r : *rows)
      in.track_radar[r.frame].push_back(r);
    usvt::log::get().info("BEV: tracks placed by {} ({} rows)", track_radar_path, rows->size());
  }
  auto reader = usvt::config::ConfigReader::from_file(o.config_dir + "/cluster.yaml");
  if (!logged(reader)) return false;
  auto loaded = usvt::cluster::load_cluster_config(*reader, "cluster");
  if (!logged(loaded)) return false;
  if (auto s = reader->finish(); !s.is_ok()) {
    usvt::log::get().error("{}", s.to_string());
    return false;
  }
  in.cluster_config = *loaded;
  return true;
}

std::optional<Inputs> load_inputs(const Options& o) {
  auto dataset = usvt::dataset::Dataset::open(o.root);
  if (!logged(dataset)) return std::nullopt;
  auto paths = dataset->sequence(o.sequence);
  if (!logged(paths)) return std::nullopt;
  auto info = usvt::dataset::read_seqinfo(paths->seqinfo);
  if (!logged(info)) return std::nullopt;
  Inputs in;
  in.paths = std::move(*paths);
  in.info = std::move(*info);
  if (!load_panels(o, in)) return std::nullopt;
  if (o.bev && !load_bev_inputs(o, in)) return std::nullopt;
  return in;
}

// The radar points drawn on a frame: its scan, else the latest one before it (radar runs at half the camera
// rate), with u, v projected where the CSV has none; counts in `uv_fill` and `failures`.
std::vector<usvt::RadarPoint> frame_radar_points(const Options& o, const Inputs& in,
                                                 const std::vector<std::uint32_t>& radar_frames,
                                                 std::uint32_t f, usvt::viz::UvFill& uv_fill, int& failures) {
  std::vector<usvt::RadarPoint> points;
  const auto it = std::upper_bound(radar_frames.begin(), radar_frames.end(), f);
  if (it == radar_frames.begin() || f - *(it - 1) > 2) return points;
  auto scan = usvt::dataset::read_radar_csv(in.paths.radar(*(it - 1)));
  if (!scan) {
    usvt::log::get().warn("{}", scan.status().to_string());
    ++failures;
    return points;
  }
  points = std::move(scan->points);
  // A CSV without u, v (raw sensor output): project with the sequence's calibration, as usvt-sync does.
  const bool any_without_uv = std::any_of(points.begin(), points.end(), [](const usvt::RadarPoint& p) {
    return (p.flags & usvt::kPointHasUv) == 0;
  });
  if (!o.no_radar && any_without_uv) {
    auto camera = usvt::viz::sequence_camera(in.paths, in.info, *(it - 1));
    const usvt::viz::UvFill fill = usvt::viz::fill_missing_uv(
        points, camera ? &*camera : nullptr, camera ? std::string() : camera.status().message());
    if (fill.no_calibration > 0) {
      if (uv_fill.no_calibration == 0)
        usvt::log::get().warn("radar points without u,v not drawn: {}", fill.calibration_problem);
      ++failures;
    }
    uv_fill.add(fill);
  } else if (!o.no_radar) {
    uv_fill.add(usvt::viz::fill_missing_uv(points, nullptr));
  }
  return points;
}

// The bird's-eye view of a frame: radar points, clusters and the last panel's tracks, placed by the tracks'
// radar positions when there are any, else by the clusters.
cv::Mat bev_view(const Inputs& in, usvt::cluster::Clusterer& clusterer,
                 const std::vector<usvt::RadarPoint>& points, std::uint32_t f, int height_px) {
  const auto clusters = clusterer.cluster_points(points);
  const auto found = in.panels.back().second.find(f);
  const std::vector<usvt::viz::VizBox> none;
  const auto& frame_boxes = found != in.panels.back().second.end() ? found->second : none;
  const auto by_radar = in.track_radar.find(f);
  const auto placed = in.track_radar.empty() ? usvt::viz::place_tracks(frame_boxes, clusters.clusters)
                      : by_radar != in.track_radar.end()
                          ? usvt::viz::place_tracks_by_radar(frame_boxes, by_radar->second)
                          : std::vector<usvt::viz::BevTrack>{};
  usvt::viz::BevStyle bev_style;
  bev_style.height_px = bev_style.width_px = height_px;
  cv::Mat view = usvt::viz::render_bev(points, clusters.labels, clusters.clusters, placed, bev_style);
  usvt::viz::draw_caption(view, "radar BEV: clusters + " + in.panels.back().first, 0.5);
  return view;
}

// The panels of a frame side by side, then the bird's-eye view with --bev.
cv::Mat compose_frame(const Options& o, const Inputs& in, usvt::cluster::Clusterer& clusterer,
                      const cv::Mat& base, const std::vector<usvt::RadarPoint>& points, std::uint32_t f) {
  const usvt::viz::RenderStyle style;
  cv::Mat composed;
  for (const auto& [caption, boxes] : in.panels) {
    cv::Mat panel = base.clone();
    if (!o.no_radar) usvt::viz::draw_radar_points(panel, points, style, o.scale);
    const auto found = boxes.find(f);
    if (found != boxes.end()) usvt::viz::draw_boxes(panel, found->second, style, o.scale);
    usvt::viz::draw_caption(panel, caption + "  frame " + std::to_string(f));
    composed = composed.empty() ? panel : usvt::viz::side_by_side(composed, panel);
  }
  if (o.bev) composed = usvt::viz::side_by_side(composed, bev_view(in, clusterer, points, f, base.rows));
  return composed;
}

// Where the frames go: NNNNNN.png files in --out and/or the --video file, opened with the first frame.
class Output {
 public:
  Output(const Options& o, const usvt::dataset::SeqInfo& info) : o_(o), info_(info) {
    if (!o_.out_dir.empty()) std::filesystem::create_directories(o_.out_dir);
  }

  [[nodiscard]] bool write(std::uint32_t f, const cv::Mat& composed) {
    if (!o_.out_dir.empty()) {
      const std::string png = o_.out_dir + "/" + usvt::dataset::frame_file_stem(f) + ".png";
      if (!cv::imwrite(png, composed)) {
        usvt::log::get().error("{}: cannot write", png);
        return false;
      }
    }
    if (o_.video.empty()) return true;
    if (!sink_open_) {
      const double rate = o_.fps > 0 ? o_.fps : info_.frame_rate_hz / o_.step;
      if (auto s = sink_.open(o_.video, rate, composed.size()); !s.is_ok()) {
        usvt::log::get().error("{}", s.to_string());
        return false;
      }
      sink_open_ = true;
      if (sink_.fell_back()) {
        std::fprintf(stderr, "no MP4 encoder in this OpenCV build; writing Motion-JPEG to %s\n",
                     sink_.path().c_str());
      }
    }
    if (auto s = sink_.write(composed); !s.is_ok()) {
      usvt::log::get().error("{}", s.to_string());
      return false;
    }
    return true;
  }

  void close() { sink_.close(); }
  // ", video PATH (FOURCC)" once the video is open, else "".
  [[nodiscard]] std::string video_text() const {
    return sink_open_ ? (sink_.path() + " (" + sink_.fourcc() + ")") : std::string();
  }

 private:
  const Options& o_;
  const usvt::dataset::SeqInfo& info_;
  usvt::viz::VideoSink sink_;
  bool sink_open_ = false;
};

// Renders the frames --from..--to every --step; a frame whose image cannot be read is skipped and counted.
// Returns the process exit code.
int render_frames(Options& o, const Inputs& in) {
  usvt::cluster::Clusterer clusterer(in.cluster_config);
  const auto radar_frames = usvt::dataset::radar_frames(in.paths);
  if (o.to == 0 || o.to > in.info.seq_length) o.to = in.info.seq_length;
  Output output(o, in.info);
  int written = 0;
  auto failures = static_cast<int>(in.parse_report.bad_rows());
  usvt::viz::UvFill uv_fill;  // where the drawn radar points' image positions came from
  for (std::uint32_t f = o.from; f <= o.to; f += o.step) {
    const std::string image_path = in.paths.image_in(in.info, f);
    cv::Mat full = cv::imread(image_path, cv::IMREAD_COLOR);
    if (full.empty()) {
      usvt::log::get().warn("{}: cannot read the image, frame skipped", image_path);
      ++failures;
      continue;
    }
    cv::Mat base;
    cv::resize(full, base, cv::Size(), o.scale, o.scale, cv::INTER_AREA);
    const auto points = frame_radar_points(o, in, radar_frames, f, uv_fill, failures);
    if (!output.write(f, compose_frame(o, in, clusterer, base, points, f)))
      return usvt::runtime::kExitFailure;
    ++written;
  }
  output.close();
  const std::string video_text = output.video_text();
  std::printf("%d frame(s) rendered%s%s%s%s, %d problem(s)\n", written, o.out_dir.empty() ? "" : " to ",
              o.out_dir.c_str(), o.video.empty() ? "" : ", video ", video_text.c_str(), failures);
  if (!o.no_radar) std::printf("radar, summed over the frames drawn: %s\n", uv_fill.summary().c_str());
  return written > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-viz")) return 0;
  CLI::App app{"usvt-viz: draw a sequence with gt or tracks, radar points and a bird's-eye view"};
  Options options;
  add_options(app, options);
  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-viz", options.log_level);
  if (!check_options(options)) return usvt::runtime::kExitUsage;
  const auto inputs = load_inputs(options);
  if (!inputs) return usvt::runtime::kExitUsage;
  return render_frames(options, *inputs);
}
