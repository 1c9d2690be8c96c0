// usvt-run: the whole pipeline in one process (no DDS) over a dataset in the USVTrack layout, real or
// simulated. Writes one MOT tracker-result file per sequence (<out>/<seq>.txt), the layout usvt-eval and
// TrackEval read.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/pipeline/runner.hpp"
#include "usvt/runtime/allocator.hpp"
#include "usvt/runtime/exit_codes.hpp"

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-run")) return 0;
  (void)usvt::runtime::keep_large_allocations_in_heap();  // as every stage process does
  CLI::App app{"usvt-run: ingest, sync, detect, cluster and track in one process, tracks out in MOT format"};
  std::string dataset_root, out_dir, config_dir = "deploy/config", split = "test", detector, tracker, preset;
  std::string rcm = "config", log_level = "info";
  std::vector<std::string> sequences;
  bool no_radar = false, quiet = false;
  app.add_option("--dataset", dataset_root, "dataset root (holds images/, radar/, ...)")->required();
  app.add_option("--out", out_dir, "output folder for <seq>.txt tracker results")->required();
  app.add_option("--config-dir", config_dir, "folder with sync.yaml, detect.yaml, cluster.yaml, track.yaml")
      ->capture_default_str();
  app.add_option("--split", split, "train, test or all (ignored when --seq is given)")->capture_default_str();
  app.add_option("--seq", sequences, "sequence name(s)");
  app.add_option("--detector", detector, "override detect.backend: classic, onnx or file");
  app.add_option("--tracker", tracker, "override track.tracker: bytetrack, ocsort, botsort, hybridsort");
  app.add_option("--preset", preset, "use a tracker preset instead of track.yaml: usvtrack or reference");
  app.add_option("--rcm", rcm, "off, on (the paper's RCM), fusion (RCM + docs/fusion.md) or config")
      ->capture_default_str();
  app.add_flag("--no-radar", no_radar, "camera only: the tracker never sees radar clusters");
  app.add_flag("--quiet", quiet, "no progress line");
  app.add_option("--log-level", log_level)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  auto& logger = *usvt::log::init("usvt-run", log_level);

  auto config = usvt::pipeline::load_pipeline_config(config_dir);
  if (!config) {
    logger.error("{}", config.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  if (!detector.empty()) {
    if (detector == "classic")
      config->detect.backend = usvt::detect::Backend::kClassic;
    else if (detector == "onnx")
      config->detect.backend = usvt::detect::Backend::kOnnx;
    else if (detector == "file")
      config->detect.backend = usvt::detect::Backend::kFile;
    else {
      logger.error("--detector: unknown backend '{}' (classic, onnx, file)", detector);
      return usvt::runtime::kExitUsage;
    }
  }
  if (!preset.empty() || !tracker.empty()) {
    auto kind = config->track.kind;
    if (!tracker.empty()) {
      const auto parsed = usvt::track::tracker_kind_from_string(tracker);
      if (!parsed) {
        logger.error("--tracker: unknown tracker '{}'", tracker);
        return usvt::runtime::kExitUsage;
      }
      kind = *parsed;
    }
    if (!preset.empty()) {
      const auto p = usvt::track::preset_from_string(preset);
      if (!p) {
        logger.error("--preset: unknown preset '{}' (usvtrack, reference)", preset);
        return usvt::runtime::kExitUsage;
      }
      const auto rcm_config = config->track.rcm;
      config->track = usvt::track::make_preset(kind, *p);
      config->track.rcm = rcm_config;
    }
    config->track.kind = kind;
  }
  if (!usvt::track::apply_rcm_mode(config->track, rcm)) {
    logger.error("--rcm: expected off, on, fusion or config, got '{}'", rcm);
    return usvt::runtime::kExitUsage;
  }
  config->use_radar = !no_radar;
  if (auto s = usvt::track::validate(config->track); !s.is_ok()) {
    logger.error("{}", s.to_string());
    return usvt::runtime::kExitUsage;
  }

  auto dataset = usvt::dataset::Dataset::open(dataset_root);
  if (!dataset) {
    logger.error("{}", dataset.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  if (sequences.empty()) {  // a split is listed: say which folders are not sequences
    for (const auto& seqinfo : dataset->missing_seqinfo())
      logger.warn("not a sequence, skipped: '{}' is missing", seqinfo);
  }
  std::vector<usvt::dataset::SequencePaths> selected;
  if (!sequences.empty()) {
    for (const auto& name : sequences) {
      auto paths = dataset->sequence(name);
      if (!paths) {
        logger.error("{}", paths.status().to_string());
        return usvt::runtime::kExitUsage;
      }
      selected.push_back(*paths);
    }
  } else if (split == "all") {
    selected = dataset->sequences();
  } else if (split == "test" || split == "train") {
    selected =
        dataset->sequences(split == "test" ? usvt::dataset::Split::kTest : usvt::dataset::Split::kTrain);
  } else {
    logger.error("--split: expected train, test or all, got '{}'", split);
    return usvt::runtime::kExitUsage;
  }
  if (selected.empty()) {
    logger.error("no sequences selected under {}", dataset_root);
    return usvt::runtime::kExitUsage;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    logger.error("cannot create {}: {}", out_dir, ec.message());
    return usvt::runtime::kExitUsage;
  }

  logger.info("tracker {} (rcm {}), detector {}, radar {}, {} sequence(s)",
              usvt::track::to_string(config->track.kind), usvt::track::rcm_mode_name(config->track),
              usvt::detect::to_string(config->detect.backend), config->use_radar ? "on" : "off",
              selected.size());
  int failures = 0;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const auto& paths = selected[i];
    const auto progress = [&](std::uint64_t done, std::uint64_t total) {
      if (quiet || (done % 25 != 0 && done != total)) return;
      std::fprintf(stderr, "\r[%zu/%zu] %-28s frame %6llu / %llu", i + 1, selected.size(), paths.name.c_str(),
                   static_cast<unsigned long long>(done), static_cast<unsigned long long>(total));
      std::fflush(stderr);
    };
    auto result = usvt::pipeline::run_sequence(paths, *config, progress);
    if (!quiet) std::fprintf(stderr, "\n");
    if (!result) {
      logger.error("{}: {}", paths.name, result.status().to_string());
      ++failures;
      continue;
    }
    const std::string out = out_dir + "/" + paths.name + ".txt";
    if (auto s = usvt::dataset::write_tracks(out, result->tracks); !s.is_ok()) {
      logger.error("{}", s.to_string());
      ++failures;
      continue;
    }
    if (config->track.fusion.enabled) {
      // Fusion: where the radar puts each track (docs/fusion.md), beside the MOT file.
      const std::string radar_out = out_dir + "/" + paths.name + ".radar.csv";
      if (auto s = usvt::dataset::write_track_radar_csv(radar_out, result->radar); !s.is_ok()) {
        logger.error("{}", s.to_string());
        ++failures;
        continue;
      }
    }
    const auto& st = result->stats;
    logger.info(
        "{}: {} frames ({} radar-less), {} detections, {} clusters, {} track rows, {:.1f} frames/s -> {}",
        st.sequence, st.frames_tracked, st.radar_less_frames, st.detections, st.clusters, st.track_rows,
        st.seconds > 0 ? static_cast<double>(st.frames_tracked) / st.seconds : 0.0, out);
    if (st.replay_errors + st.detector_failures > 0) {
      logger.warn("{}: {} replay errors, {} detector failures (see the log above)", st.sequence,
                  st.replay_errors, st.detector_failures);
    }
  }
  return failures == 0 ? 0 : 1;
}
