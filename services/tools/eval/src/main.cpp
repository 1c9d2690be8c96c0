// usvt-eval: TrackEval-exact tracking metrics (HOTA, CLEAR, Identity) and COCO-style detection mAP for
// MOT-challenge folders. Prints a table and writes JSON and CSV.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/eval/detection.hpp"
#include "usvt/eval/mot_input.hpp"
#include "usvt/eval/report.hpp"
#include "usvt/eval/trackeval.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// 0 or 1 for the first class id of ship/boat/vessel; "auto" decides from the gt class ids.
usvt::Expected<int> resolve_numbering(const std::string& numbering,
                                      const std::vector<usvt::eval::SequenceInput>& seqs) {
  if (numbering == "0" || numbering == "zero_based") return 0;
  if (numbering == "1" || numbering == "one_based") return 1;
  if (numbering != "auto") {
    return usvt::error(usvt::StatusCode::kInvalidArgument, "--class-numbering must be auto, 0 or 1");
  }
  bool ambiguous = false;
  auto first_id = usvt::eval::detect_first_class_id(seqs, ambiguous);
  if (!first_id) {
    return usvt::error(first_id.status().code(), first_id.status().message() + "; pass --class-numbering");
  }
  if (ambiguous) {
    usvt::log::get().warn("gt class ids are only 1/2: assuming 1-based numbering (ship=1, boat=2, vessel=3)");
  }
  return *first_id;
}

int fail(const usvt::Status& status) {
  usvt::log::get().error("{}", status.to_string());
  return usvt::runtime::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-eval")) return 0;
  usvt::log::init("usvt-eval", "warn");
  CLI::App app{"usvt-eval: TrackEval-exact HOTA/CLEAR/Identity and COCO-style detection mAP"};
  app.require_subcommand(1);

  std::string gt_root;
  std::string split = "test";
  std::string seqs_arg;
  std::string benchmark = "usvtrack";
  std::string numbering = "auto";
  std::string classes_arg;
  std::string json_path;
  std::string csv_path;
  bool no_preprocessing = false;
  bool class_agnostic = false;
  bool quiet = false;

  CLI::App* track = app.add_subcommand("track", "tracking metrics of one tracker's result files");
  std::string tracker_dir;
  track
      ->add_option("--gt", gt_root,
                   "gt root: <root>/<seq>/gt/gt.txt, or a USVTrack root with images/<split>/")
      ->required();
  track->add_option("--tracker", tracker_dir, "folder with one <seq>.txt per sequence")->required();
  CLI::App* det = app.add_subcommand("det", "COCO-style detection mAP of per-sequence detection files");
  std::string det_dir;
  det->add_option("--gt", gt_root, "gt root (as for track)")->required();
  det->add_option("--det", det_dir, "folder with one <seq>.txt per sequence: frame,-1,x,y,w,h,conf,class")
      ->required();
  for (CLI::App* sub : {track, det}) {
    sub->add_option("--split", split, "split folder of a USVTrack root (images/<split>)");
    sub->add_option("--seqs", seqs_arg, "comma-separated sequences (default: all under the gt root)");
    sub->add_option("--benchmark", benchmark, "usvtrack (ship/boat/vessel), mot17 or mot20 (pedestrian)");
    sub->add_option("--class-numbering", numbering, "usvtrack class ids: auto, 0 (0/1/2) or 1 (1/2/3)");
    sub->add_option("--classes", classes_arg, "comma-separated subset of ship,boat,vessel");
    sub->add_flag("--class-agnostic", class_agnostic, "evaluate all usvtrack classes as one class 'all'");
    sub->add_option("--json", json_path, "write the results as JSON");
    sub->add_option("--csv", csv_path, "write the results as CSV");
    sub->add_flag("--quiet", quiet, "do not print the table");
  }
  track->add_flag("--no-preprocessing", no_preprocessing,
                  "TrackEval's DO_PREPROC=False: no distractor removal, no gt class validity check");
  CLI11_PARSE(app, argc, argv);

  const std::string results_dir = track->parsed() ? tracker_dir : det_dir;
  auto paths = usvt::eval::discover_sequences(gt_root, results_dir, split, split_list(seqs_arg));
  if (!paths) return fail(paths.status());
  auto sequences = usvt::eval::load_sequences(
      *paths, det->parsed() ? usvt::eval::MotFileKind::kDetection : usvt::eval::MotFileKind::kTracker);
  if (!sequences) return fail(sequences.status());

  usvt::eval::ClassScheme scheme;
  if (benchmark == "mot17" || benchmark == "mot20") {
    scheme = usvt::eval::mot_challenge_scheme(benchmark == "mot20");
  } else if (benchmark == "usvtrack") {
    auto first_id = resolve_numbering(numbering, *sequences);
    if (!first_id) return fail(first_id.status());
    scheme = usvt::eval::usvtrack_scheme(*first_id, class_agnostic);
    if (!classes_arg.empty() && !class_agnostic) {
      std::vector<usvt::eval::EvalClass> chosen;
      for (const std::string& name : split_list(classes_arg)) {
        const auto it = std::find_if(scheme.classes.begin(), scheme.classes.end(),
                                     [&](const usvt::eval::EvalClass& c) { return c.name == name; });
        if (it == scheme.classes.end()) {
          return fail(usvt::error(usvt::StatusCode::kInvalidArgument,
                                  "--classes: unknown class '" + name + "' (ship, boat, vessel)"));
        }
        chosen.push_back(*it);
      }
      scheme.classes = chosen;
    }
  } else {
    return fail(usvt::error(usvt::StatusCode::kInvalidArgument,
                            "--benchmark must be usvtrack, mot17 or mot20, not '" + benchmark + "'"));
  }
  const char* mode_name = scheme.mode == usvt::eval::ClassMode::kMotChallenge ? "mot_challenge"
                          : scheme.mode == usvt::eval::ClassMode::kPerClass   ? "per_class"
                                                                              : "class_agnostic";

  if (det->parsed()) {
    auto result = usvt::eval::evaluate_detections(*sequences, scheme);
    if (!result) return fail(result.status());
    if (!quiet) std::fputs(usvt::eval::format_detection_table(*result).c_str(), stdout);
    if (!json_path.empty()) {
      const usvt::Status s =
          usvt::eval::write_text_file(json_path, usvt::eval::format_detection_json(*result));
      if (!s.is_ok()) return fail(s);
    }
    if (!csv_path.empty()) {
      const usvt::Status s = usvt::eval::write_text_file(csv_path, usvt::eval::format_detection_csv(*result));
      if (!s.is_ok()) return fail(s);
    }
    return 0;
  }

  usvt::eval::EvalOptions options;
  options.preprocessing = !no_preprocessing;
  auto result = usvt::eval::evaluate(*sequences, scheme, options);
  if (!result) return fail(result.status());
  usvt::eval::ReportInfo info;
  info.tracker_name = std::filesystem::path(tracker_dir).filename().string();
  if (info.tracker_name.empty())
    info.tracker_name = std::filesystem::path(tracker_dir).parent_path().filename().string();
  info.class_mode = mode_name;
  info.preprocessing = options.preprocessing;
  if (!quiet) std::fputs(usvt::eval::format_table(*result, info).c_str(), stdout);
  if (!json_path.empty()) {
    const usvt::Status s = usvt::eval::write_text_file(json_path, usvt::eval::format_json(*result, info));
    if (!s.is_ok()) return fail(s);
  }
  if (!csv_path.empty()) {
    const usvt::Status s = usvt::eval::write_text_file(csv_path, usvt::eval::format_csv(*result));
    if (!s.is_ok()) return fail(s);
  }
  return 0;
}
