// usvt-sim: writes simulated sequences in the USVTrack layout.
//   usvt-sim --suite standard --seed 1 --out DIR          the fixed standard suite (14 sequences)
//   usvt-sim --suite mini --out DIR                       4 short 960x540 sequences for CI
//   usvt-sim --preset canal_bridge_rain --out DIR [--duration S | --frames N] [--width W --height H]
//   usvt-sim --scenario my.yaml --out DIR
//   usvt-sim stats DIR [--split train|test]               statistics in the paper's Table format (markdown)
//   usvt-sim failures DIR [--split train|test]            camera failures and radar returns per sequence
//   usvt-sim figure DIR --sequence NAME --frame N --out FILE.jpg
//   usvt-sim presets [--export DIR]                       list presets, or write them as YAML files
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/sim/failures.hpp"
#include "usvt/sim/generator.hpp"
#include "usvt/sim/scenario.hpp"
#include "usvt/sim/stats.hpp"

namespace {

int fail(const usvt::Status& status) {
  usvt::log::get().error("{}", status.to_string());
  return usvt::runtime::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-sim")) return 0;
  CLI::App app{"usvt-sim: waterway scenario simulator writing the USVTrack layout"};
  std::string suite_name, scenario_path, preset_name, out_dir, log_level = "info";
  unsigned long long seed = 1;
  double duration_s = 0.0;
  unsigned frames = 0;
  int width = 0, height = 0, threads = 2;
  bool quiet = false, no_images = false;
  app.add_option("--suite", suite_name, "named suite: standard | mini");
  app.add_option("--scenario", scenario_path, "scenario YAML file");
  app.add_option("--preset", preset_name, "named scenario preset (see `usvt-sim presets`)");
  app.add_option("--seed", seed, "random seed (suites derive one per sequence)");
  app.add_option("--out", out_dir, "dataset root to write");
  app.add_option("--duration", duration_s, "override: sequence duration [s]");
  app.add_option("--frames", frames, "override: number of camera frames");
  app.add_option("--width", width, "override: image width [px]");
  app.add_option("--height", height, "override: image height [px]");
  app.add_option("--threads", threads, "rendering threads")->check(CLI::Range(1, 64));
  app.add_flag("--quiet", quiet, "no progress output");
  app.add_flag("--no-images", no_images, "skip rendering (annotations and sensors only)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error");

  auto* stats_cmd = app.add_subcommand("stats", "dataset statistics in the paper's Table format");
  std::string stats_dir, stats_split;
  stats_cmd->add_option("dir", stats_dir, "dataset root")->required();
  stats_cmd->add_option("--split", stats_split, "train | test (default both)");

  auto* failures_cmd = app.add_subcommand(
      "failures",
      "per sequence: gt boxes without or with only low-score detections, gt jumps, radar returns");
  std::string failures_dir, failures_split;
  failures_cmd->add_option("dir", failures_dir, "dataset root")->required();
  failures_cmd->add_option("--split", failures_split, "train | test (default both)");

  auto* figure_cmd =
      app.add_subcommand("figure", "image with gt boxes and radar points (colour range, size power)");
  std::string figure_dir, figure_seq, figure_out;
  unsigned figure_frame = 1;
  int figure_width = 960;
  figure_cmd->add_option("dir", figure_dir, "dataset root")->required();
  figure_cmd->add_option("--sequence", figure_seq, "sequence name")->required();
  figure_cmd->add_option("--frame", figure_frame, "frame (nearest frame with a radar scan is used)");
  figure_cmd->add_option("--out", figure_out, "output JPEG")->required();
  figure_cmd->add_option("--max-width", figure_width, "output width limit [px]");

  auto* presets_cmd = app.add_subcommand("presets", "list the scenario presets");
  std::string export_dir;
  presets_cmd->add_option("--export", export_dir, "write <name>.yaml for every preset into this directory");

  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-sim", log_level);

  if (*stats_cmd) {
    usvt::dataset::ParseReport report;
    auto stats = usvt::sim::compute_stats(stats_dir, stats_split, &report);
    if (!stats) return fail(stats.status());
    std::printf("%s", usvt::sim::format_stats_markdown(*stats).c_str());
    if (!report.clean()) usvt::log::get().warn("parse problems: {}", report.summary());
    return 0;
  }
  if (*failures_cmd) {
    usvt::dataset::ParseReport report;
    auto failures = usvt::sim::compute_failures(failures_dir, failures_split, 0.5, &report);
    if (!failures) return fail(failures.status());
    if (failures->empty())
      return fail(usvt::Status(usvt::StatusCode::kNotFound, "no sequences in " + failures_dir));
    std::printf("%s", usvt::sim::format_failures_markdown(*failures).c_str());
    if (!report.clean()) usvt::log::get().warn("parse problems: {}", report.summary());
    return 0;
  }
  if (*figure_cmd) {
    const usvt::Status st =
        usvt::sim::draw_radar_overlay(figure_dir, figure_seq, figure_frame, figure_out, figure_width);
    if (!st.is_ok()) return fail(st);
    std::printf("wrote %s\n", figure_out.c_str());
    return 0;
  }
  if (*presets_cmd) {
    for (const auto& name : usvt::sim::preset_names()) {
      if (export_dir.empty()) {
        std::printf("%s\n", name.c_str());
        continue;
      }
      auto text = usvt::sim::preset_yaml(name);
      const std::string path = export_dir + "/" + name + ".yaml";
      std::FILE* file = std::fopen(path.c_str(), "wb");
      if (file == nullptr) return fail(usvt::error(usvt::StatusCode::kIoError, "cannot write " + path));
      std::fputs(text->c_str(), file);
      std::fclose(file);
      std::printf("wrote %s\n", path.c_str());
    }
    return 0;
  }

  const int sources =
      (suite_name.empty() ? 0 : 1) + (scenario_path.empty() ? 0 : 1) + (preset_name.empty() ? 0 : 1);
  if (sources != 1 || out_dir.empty()) {
    std::fprintf(stderr, "give exactly one of --suite, --scenario, --preset, and --out DIR (see --help)\n");
    return usvt::runtime::kExitUsage;
  }
  std::vector<usvt::sim::Scenario> scenarios;
  if (!suite_name.empty()) {
    usvt::sim::SuiteOverrides overrides;
    overrides.duration_s = duration_s;
    overrides.frames = frames;
    overrides.width_px = width;
    overrides.height_px = height;
    auto list = usvt::sim::suite_scenarios(suite_name, seed, overrides);
    if (!list) return fail(list.status());
    scenarios = std::move(*list);
  } else {
    auto s =
        scenario_path.empty() ? usvt::sim::preset(preset_name) : usvt::sim::load_scenario_file(scenario_path);
    if (!s) return fail(s.status());
    if (app.count("--seed") > 0 || !preset_name.empty()) s->seed = seed;
    if (duration_s > 0.0) s->duration_s = duration_s;
    if (frames > 0) s->frames = frames;
    if (width > 0) s->camera.width_px = width;
    if (height > 0) s->camera.height_px = height;
    scenarios.push_back(std::move(*s));
  }

  usvt::sim::GenerateOptions options;
  options.threads = threads;
  options.write_images = !no_images;
  if (!quiet) {
    options.progress = [](const std::string& name, std::uint32_t done, std::uint32_t total) {
      std::fprintf(stderr, "\r%-32s %6u / %6u frames", name.c_str(), done, total);
      if (done == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t total_frames = 0;
  double image_seconds = 0.0;
  for (const auto& s : scenarios) {
    usvt::log::get().debug("scenario {}:\n{}", s.name, usvt::sim::to_yaml(s));
    auto report = usvt::sim::generate_sequence(s, out_dir, options);
    if (!report) return fail(report.status());
    total_frames += report->frames;
    image_seconds += report->image_seconds;
    std::printf(
        "%s (%s): %u frames %dx%d, %zu gt rows, %zu det rows, %zu radar scans (%zu points), %zu gps, %zu "
        "imu, "
        "%.1f s (%.1f frames/s images)\n",
        report->name.c_str(), report->split.c_str(), report->frames, s.camera.width_px, s.camera.height_px,
        report->gt_rows, report->det_rows, report->radar_scans, report->radar_points, report->gps_fixes,
        report->imu_samples, report->seconds,
        report->image_seconds > 0.0 ? report->frames / report->image_seconds : 0.0);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("total: %zu sequences, %llu frames in %.1f s (%.1f frames/s overall, %.1f frames/s images)\n",
              scenarios.size(), static_cast<unsigned long long>(total_frames), seconds,
              seconds > 0 ? total_frames / seconds : 0.0,
              image_seconds > 0 ? total_frames / image_seconds : 0.0);
  return 0;
}
