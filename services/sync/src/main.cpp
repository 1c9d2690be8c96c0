// usvt-sync (offline mode): synchronises one dataset sequence without DDS and writes the synced frames as
// files.
//   usvt-sync --dataset ROOT --seq NAME --out DIR [--config deploy/config/sync.yaml] [--calibration FILE]

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "dds_node.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/sync/offline.hpp"

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-sync")) return 0;
  // Offline mode over a dataset when --seq/--out are given; otherwise the DDS process.
  const bool help = usvt::cli::help_requested(argc, argv);
  if (!help && !usvt::cli::has_option(argc, argv, {"--seq", "--out"}))
    return usvt::sync::run_dds_node(argc, argv);
  CLI::App app{
      "usvt-sync: pair camera frames with radar scans and ego pose, offline over a dataset directory"};
  usvt::sync::OfflineOptions options;
  std::string config_path;
  std::string log_level = "info";
  bool no_points = false;
  app.add_option("--dataset", options.dataset_root, "dataset root (images/, radar/, gps/, imu/, calib/)")
      ->required();
  app.add_option("--seq", options.sequence, "sequence name")->required();
  app.add_option("--out", options.out_dir, "output directory (frames.csv, points/, counters.yaml)")
      ->required();
  app.add_option("--config", config_path, "sync configuration YAML (section 'sync'); defaults when absent");
  app.add_option("--calibration", options.calibration_file, "calibration file overriding the dataset's");
  app.add_flag("--no-points", no_points, "write frames.csv only");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  if (help) {
    return usvt::cli::print_two_mode_help(app, argv, "--seq/--out",
                                          [&] { return usvt::sync::run_dds_node(argc, argv); });
  }
  CLI11_PARSE(app, argc, argv);
  options.write_points = !no_points;
  usvt::log::init("usvt-sync", log_level);

  if (!config_path.empty()) {
    auto reader = usvt::config::ConfigReader::from_file(config_path);
    if (!reader) {
      usvt::log::get().error("{}", reader.status().to_string());
      return usvt::runtime::kExitUsage;
    }
    options.config = usvt::sync::read_sync_config(*reader);
    reader->accept_subtree("sync.calibration");
    const usvt::Status status = reader->finish();
    if (!status.is_ok()) {
      usvt::log::get().error("{}", status.to_string());
      return usvt::runtime::kExitUsage;
    }
    usvt::log::get().info("effective configuration:\n{}", reader->effective_yaml());
  }

  auto result = usvt::sync::run_offline(options);
  if (!result) {
    usvt::log::get().error("{}", result.status().to_string());
    return usvt::runtime::kExitFailure;
  }
  const auto& c = result->counters;
  std::printf("sequence %s: %zu frames written to %s\n", options.sequence.c_str(), result->frames_written,
              options.out_dir.c_str());
  std::printf("  radar-less %llu, pose extrapolated %llu, no pose %llu, forced %llu\n",
              static_cast<unsigned long long>(c.radar_less),
              static_cast<unsigned long long>(c.pose_extrapolated),
              static_cast<unsigned long long>(c.no_pose), static_cast<unsigned long long>(c.forced_releases));
  std::printf(
      "  radar files %zu (failed %zu, stamped from frame %zu), scans unpaired %llu, duplicates %llu\n",
      result->radar_files, result->radar_files_failed, result->radar_stamps_from_frame,
      static_cast<unsigned long long>(c.radar_scans_unpaired),
      static_cast<unsigned long long>(c.stream(usvt::sync::Stream::kRadar).duplicates));
  std::printf("  points in image %llu, behind camera %llu, outside image %llu, non-finite dropped %llu\n",
              static_cast<unsigned long long>(c.points_in_image),
              static_cast<unsigned long long>(c.points_behind_camera),
              static_cast<unsigned long long>(c.points_outside_image),
              static_cast<unsigned long long>(c.non_finite_points_dropped));
  std::printf("  bad rows %zu\n", result->bad_rows);
  for (const auto& m : result->messages)
    std::printf("    %s\n", m.c_str());
  return usvt::runtime::kExitOk;
}
