#include "usvt/bench/bench.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/sim/generator.hpp"

namespace usvt::bench {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Runs fn(0..count-1) on `jobs` threads; each index exactly once.
void parallel_for(std::size_t count, int jobs, const std::function<void(std::size_t)>& fn) {
  const auto workers = static_cast<std::size_t>(std::max(1, jobs));
  if (workers == 1 || count <= 1) {
    for (std::size_t i = 0; i < count; ++i)
      fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < std::min(workers, count); ++w) {
    threads.emplace_back([&] {
      for (std::size_t i = next++; i < count; i = next++)
        fn(i);
    });
  }
  for (auto& t : threads)
    t.join();
}

std::string file_safe(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (c == '/' || c == ' ') c = '_';
  }
  return out;
}

Expected<pipeline::PipelineConfig> variant_config(const Variant& variant,
                                                  const pipeline::PipelineConfig& base) {
  pipeline::PipelineConfig config = base;
  config.track.kind = variant.kind;
  config.track.rcm.enabled = variant.rcm;
  config.track.fusion.enabled = false;
  if (variant.adjust) variant.adjust(config.track);
  config.use_radar = variant.use_radar;
  config.detect.backend = detect::Backend::kFile;
  // Camera motion costs a JPEG decode per frame; only BoT-SORT's compensation uses it.
  config.detect.motion.enabled =
      variant.kind == track::TrackerKind::kBotSort && config.track.botsort.camera_motion_compensation;
  if (auto s = track::validate(config.track); !s.is_ok()) {
    return Status(s.code(), "variant " + variant.name + ": " + s.message());
  }
  return config;
}

struct RunOutcome {
  Status status;
  SequenceMetrics metrics;
  pipeline::SequenceStats stats;
  RadarErrors radar_errors;
};

RunOutcome run_one(const BenchSequence& sequence, const Variant& variant,
                   const pipeline::PipelineConfig& config, const std::string& tracks_dir) {
  RunOutcome outcome;
  auto result = pipeline::run_sequence(sequence.paths, config);
  if (!result) {
    outcome.status = Status(result.status().code(),
                            variant.name + " on " + sequence.label + ": " + result.status().message());
    return outcome;
  }
  outcome.stats = result->stats;
  outcome.radar_errors = radar_errors(result->tracks, result->radar, sequence.gt_rows, sequence.radar_truth);
  std::string source = variant.name + "/" + sequence.label;
  if (!tracks_dir.empty()) {
    const std::string dir = tracks_dir + "/" + file_safe(variant.name);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    source = dir + "/" + sequence.label + ".txt";
    if (auto s = dataset::write_tracks(source, result->tracks); !s.is_ok()) {
      outcome.status = s;
      return outcome;
    }
  }
  auto metrics = evaluate_tracks(sequence.truth, result->tracks, source);
  if (!metrics) {
    outcome.status = metrics.status();
    return outcome;
  }
  outcome.metrics = std::move(*metrics);
  return outcome;
}

// One sequence's run added to its variant's totals.
void add_outcome(VariantResult& result, RunOutcome& o) {
  result.per_sequence.push_back(std::move(o.metrics));
  result.track_rows += o.stats.track_rows;
  result.clusters += o.stats.clusters;
  result.detections += o.stats.detections;
  result.problems += o.stats.replay_errors + o.stats.detector_failures;
  result.seconds += o.stats.seconds;
  result.radar_errors.append(o.radar_errors);
}

bool sequence_is_current(const dataset::SequencePaths& paths, const sim::Scenario& scenario) {
  std::error_code ec;
  if (!std::filesystem::exists(paths.seqinfo, ec) || !std::filesystem::exists(paths.gt, ec) ||
      !std::filesystem::exists(paths.det, ec)) {
    return false;
  }
  auto written = load_sequence_scenario(paths);
  return written && sim::to_yaml(*written) == sim::to_yaml(scenario);
}

}  // namespace

namespace {

std::string tracker_label(track::TrackerKind kind) {
  switch (kind) {
    case track::TrackerKind::kByteTrack:
      return "ByteTrack";
    case track::TrackerKind::kOcSort:
      return "OC-SORT";
    case track::TrackerKind::kBotSort:
      return "BoT-SORT";
    case track::TrackerKind::kHybridSort:
      return "Hybrid-SORT";
  }
  return "?";
}

}  // namespace

std::vector<Variant> default_variants() {
  using track::TrackerKind;
  const auto enable_fusion = [](track::TrackerConfig& c) { c.fusion.enabled = true; };
  std::vector<Variant> v;
  const std::vector<std::pair<TrackerKind, std::string>> trackers{{TrackerKind::kByteTrack, "ByteTrack"},
                                                                  {TrackerKind::kOcSort, "OC-SORT"},
                                                                  {TrackerKind::kBotSort, "BoT-SORT"},
                                                                  {TrackerKind::kHybridSort, "Hybrid-SORT"}};
  for (const auto& [kind, label] : trackers) {
    const std::string id = track::to_string(kind);
    v.push_back({id, label, kind, false, true, false, "", {}});
    v.push_back({id + "+rcm", "+ RCM", kind, true, true, false, id, {}});
    v.push_back({id + "+fusion", "+ fusion", kind, true, true, false, id, enable_fusion});
  }
  // The fusion's parts, one off at a time, and its controls (docs/fusion.md), for every tracker.
  for (const auto& [kind, label] : trackers) {
    const std::string id = track::to_string(kind);
    const auto part = [&, kind = kind, label = label](const std::string& suffix, const std::string& what,
                                                      std::function<void(track::TrackerConfig&)> adjust,
                                                      bool use_radar = true) {
      v.push_back({id + "+fusion/" + suffix, label + " + fusion, " + what, kind, true, use_radar, true, id,
                   [adjust](track::TrackerConfig& c) {
                     c.fusion.enabled = true;
                     if (adjust) adjust(c);
                   }});
    };
    part("no-rcm", "camera second stage (no RCM)", [](track::TrackerConfig& c) { c.rcm.enabled = false; });
    part("no-position-gate", "no position gate",
         [](track::TrackerConfig& c) { c.fusion.position_gate = false; });
    part("no-relaxed", "no relaxed association", [](track::TrackerConfig& c) { c.fusion.relaxed = false; });
    part("no-hidden", "no hidden coasting past coast_max_s",
         [](track::TrackerConfig& c) { c.fusion.coast_hidden_max_s = 0.0; });
    part("no-refind", "no IoU re-find of coasting tracks",
         [](track::TrackerConfig& c) { c.fusion.refind_min_iou = 0.0; });
    part("no-coast-hold", "coasts never held on the prediction (coast_hold_iou 0)",
         [](track::TrackerConfig& c) { c.fusion.coast_hold_iou = 0.0; });
    part("no-shared-refusal", "relaxed pairs and coasts also through a shared cluster (relaxed_shared_s 0)",
         [](track::TrackerConfig& c) { c.fusion.relaxed_shared_s = 0.0; });
    part("no-shared-hold", "coasts on a shared cluster not held (shared_hold off)",
         [](track::TrackerConfig& c) { c.fusion.shared_hold = false; });
    part("no-detections-first", "one cluster pass (no detections first)",
         [](track::TrackerConfig& c) { c.fusion.detections_first = false; });
    part("no-coast", "no coasting", [](track::TrackerConfig& c) { c.fusion.coast = false; });
    part("no-revive", "no radar revival of lost tracks",
         [](track::TrackerConfig& c) { c.fusion.revive_max_s = 0.0; });
    part("radar-births", "with radar-backed births (not kept)",
         [](track::TrackerConfig& c) { c.fusion.radar_births = true; });
    part("coast-prediction", "coasting on the prediction alone (control)",
         [](track::TrackerConfig& c) { c.fusion.coast_without_radar = true; });
    part("noradar", "without radar input (control)", {}, false);
  }
  const auto ablation = [&](const std::string& suffix, const std::string& label,
                            std::function<void(track::TrackerConfig&)> adjust, bool use_radar = true) {
    v.push_back({"bytetrack+rcm/" + suffix, label, TrackerKind::kByteTrack, true, use_radar, true,
                 "bytetrack", std::move(adjust)});
  };
  ablation("missing0.3", "RCM, missing_radar_distance 0.3",
           [](track::TrackerConfig& c) { c.rcm.missing_radar_distance = 0.3; });
  ablation("missing0.7", "RCM, missing_radar_distance 0.7",
           [](track::TrackerConfig& c) { c.rcm.missing_radar_distance = 0.7; });
  ablation("velstd0.5", "RCM, min_velocity_std_mps 0.5",
           [](track::TrackerConfig& c) { c.rcm.min_velocity_std_mps = 0.5; });
  ablation("procnoise0.2", "RCM, velocity_process_noise_mps 0.2",
           [](track::TrackerConfig& c) { c.rcm.velocity_process_noise_mps = 0.2; });
  ablation("noradial", "RCM, no radial-only evidence",
           [](track::TrackerConfig& c) { c.rcm.radial_evidence = false; });
  ablation("unscaled", "RCM, unscaled Mahalanobis D_radar",
           [](track::TrackerConfig& c) { c.rcm.radar_gate_probability = 0.0; });
  ablation("stage1gate", "RCM + stage-1 radar gate",
           [](track::TrackerConfig& c) { c.rcm.stage1_radar_gate = true; });
  ablation("keepalive", "RCM + radar keep-alive",
           [](track::TrackerConfig& c) { c.rcm.radar_keepalive = true; });
  ablation("gate+keepalive", "RCM + gate + keep-alive", [](track::TrackerConfig& c) {
    c.rcm.stage1_radar_gate = true;
    c.rcm.radar_keepalive = true;
  });
  ablation("noradar", "RCM without radar input (control)", {}, false);
  // The SORT family's camera-only BYTE stage admits IoU >= iou_thresh (0.3 / 0.25), RCM only IoU >= 1 -
  // theta_iou (0.5): these rows give RCM the BYTE stage's own IoU gate (assignment limit raised to the
  // largest ungated cost).
  const auto sort_gate = [&](TrackerKind kind, const std::string& id, const std::string& label,
                             double iou_min) {
    v.push_back({id + "+rcm/byte-iou", label, kind, true, true, true, id, [iou_min](track::TrackerConfig& c) {
                   c.rcm.theta_iou = 1.0 - iou_min;
                   c.rcm.assignment_thresh =
                       c.rcm.alpha * c.rcm.theta_rcm + (1.0 - c.rcm.alpha) * c.rcm.theta_iou;
                 }});
  };
  sort_gate(TrackerKind::kOcSort, "ocsort", "OC-SORT + RCM, theta_iou 0.7 (BYTE's IoU 0.3)", 0.3);
  sort_gate(TrackerKind::kHybridSort, "hybridsort", "Hybrid-SORT + RCM, theta_iou 0.75 (BYTE's IoU 0.25)",
            0.25);
  return v;
}

namespace {

std::vector<std::uint64_t> bench_seeds(const BenchOptions& options) {
  return options.seeds.empty() ? std::vector<std::uint64_t>{options.seed} : options.seeds;
}

}  // namespace

Expected<std::vector<BenchSequence>> prepare_suite(const BenchOptions& options, bool& generated,
                                                   const ProgressSink& progress) {
  generated = false;
  if (options.split != "test" && options.split != "train")
    return Status(StatusCode::kInvalidArgument, "split must be test or train, got '" + options.split + "'");
  auto entries = sim::suite(options.suite);
  if (!entries) return entries.status();
  std::map<std::string, std::string> preset_of;
  for (const auto& e : *entries)
    preset_of[e.sequence] = e.preset;
  const std::vector<std::uint64_t> seeds = bench_seeds(options);
  const bool pooled = seeds.size() > 1;
  const dataset::Split split = options.split == "test" ? dataset::Split::kTest : dataset::Split::kTrain;

  std::vector<BenchSequence> sequences;
  for (const std::uint64_t seed : seeds) {
    auto scenarios = sim::suite_scenarios(options.suite, seed);
    if (!scenarios) return scenarios.status();
    const std::string root = pooled ? options.data_dir + "/seed" + std::to_string(seed) : options.data_dir;
    for (const auto& scenario : *scenarios) {
      if (scenario.split != options.split) continue;
      BenchSequence seq;
      seq.seed = seed;
      seq.paths = dataset::SequencePaths::make(root, split, scenario.name);
      seq.label = pooled ? "s" + std::to_string(seed) + "-" + scenario.name : scenario.name;
      if (!sequence_is_current(seq.paths, scenario)) {
        if (progress) progress("generating " + seq.label);
        sim::GenerateOptions gen;
        gen.threads = options.sim_threads;
        auto report = sim::generate_sequence(scenario, root, gen);
        if (!report) return report.status();
        generated = true;
      }
      seq.preset = preset_of[scenario.name];
      seq.groups = condition_groups(scenario, options.conditions);
      auto truth = load_truth(seq.label, seq.paths.seqinfo, seq.paths.gt);
      if (!truth) return truth.status();
      seq.frames = static_cast<std::uint32_t>(truth->num_frames);
      seq.truth = std::move(*truth);
      auto radar_truth = load_radar_truth(sim::radar_truth_path(seq.paths));
      if (!radar_truth) return radar_truth.status();
      seq.radar_truth = std::move(*radar_truth);
      if (seq.radar_truth.present) {
        auto gt_rows = dataset::read_gt(seq.paths.gt);
        if (!gt_rows) return gt_rows.status();
        seq.gt_rows = std::move(gt_rows->rows);
      }
      sequences.push_back(std::move(seq));
    }
  }
  if (sequences.empty()) {
    return Status(StatusCode::kInvalidArgument,
                  "suite '" + options.suite + "' has no " + options.split + " sequences");
  }
  return sequences;
}

Expected<VariantResult> run_variant_on(const std::vector<BenchSequence>& sequences, const Variant& variant,
                                       const pipeline::PipelineConfig& base, int jobs,
                                       const std::string& tracks_dir, const ProgressSink& progress) {
  auto config = variant_config(variant, base);
  if (!config) return config.status();
  std::vector<RunOutcome> outcomes(sequences.size());
  std::mutex mutex;
  parallel_for(sequences.size(), jobs, [&](std::size_t i) {
    outcomes[i] = run_one(sequences[i], variant, *config, tracks_dir);
    if (progress) {
      const std::lock_guard<std::mutex> lock(mutex);
      progress(variant.name + " " + sequences[i].label);
    }
  });
  VariantResult result;
  result.variant = variant;
  for (auto& o : outcomes) {
    if (!o.status.is_ok()) return o.status;
    add_outcome(result, o);
  }
  return result;
}

namespace {

// Detections of every frame of one sequence from one backend.
Expected<std::vector<FrameDetectionList>> detect_sequence(const BenchSequence& sequence,
                                                          detect::DetectorConfig config) {
  if (config.backend == detect::Backend::kFile) config.file.det_path = sequence.paths.det;
  config.motion.enabled = false;
  auto detector = detect::make_detector(config);
  if (!detector) return detector.status();
  auto info = dataset::read_seqinfo(sequence.paths.seqinfo);
  if (!info) return info.status();
  const auto stamps = dataset::derived_timestamps(*info);
  std::vector<FrameDetectionList> frames(info->seq_length);
  for (std::uint32_t f = 1; f <= info->seq_length; ++f) {
    auto frame = dataset::read_camera_frame(sequence.paths, *info, f, stamps[f - 1]);
    if (!frame) return frame.status();
    auto dets = (*detector)->detect(*frame);
    if (!dets) return dets.status();
    for (const auto& d : dets->detections) {
      frames[f - 1].boxes.push_back(d.box);
      frames[f - 1].scores.push_back(d.score);
      frames[f - 1].classes.push_back(d.class_id);
    }
  }
  return frames;
}

}  // namespace

Expected<BenchResult> run_benchmark(const BenchOptions& options, const pipeline::PipelineConfig& base,
                                    const ProgressSink& progress) {
  BenchResult result;
  result.suite = options.suite;
  result.seed = options.seed;
  result.seeds = bench_seeds(options);
  result.split = options.split;
  const auto gen_start = Clock::now();
  auto sequences = prepare_suite(options, result.generated, progress);
  if (!sequences) return sequences.status();
  result.sequences = std::move(*sequences);
  result.generate_seconds = seconds_since(gen_start);

  std::vector<Variant> variants;
  for (auto& v : default_variants()) {
    if (options.only.empty() ||
        std::find(options.only.begin(), options.only.end(), v.name) != options.only.end()) {
      variants.push_back(std::move(v));
    }
  }
  std::vector<pipeline::PipelineConfig> configs;
  for (const auto& v : variants) {
    auto c = variant_config(v, base);
    if (!c) return c.status();
    configs.push_back(std::move(*c));
  }

  // All (variant, sequence) runs in one pool, longest sequences first for a balanced finish.
  const std::size_t num_seq = result.sequences.size();
  std::vector<std::size_t> order(variants.size() * num_seq);
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return result.sequences[a % num_seq].frames > result.sequences[b % num_seq].frames;
  });
  std::vector<RunOutcome> outcomes(order.size());
  const std::string tracks_dir =
      options.write_tracks && !options.out_dir.empty() ? options.out_dir + "/tracks" : "";
  std::mutex mutex;
  std::size_t done = 0;
  const auto track_start = Clock::now();
  parallel_for(order.size(), options.jobs, [&](std::size_t k) {
    const std::size_t item = order[k];
    const std::size_t v = item / num_seq;
    const std::size_t s = item % num_seq;
    outcomes[item] = run_one(result.sequences[s], variants[v], configs[v], tracks_dir);
    if (progress) {
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      char line[256];
      std::snprintf(line, sizeof line, "[%zu/%zu] %-28s %-30s %5u frames %6.1f s", done, order.size(),
                    variants[v].name.c_str(), result.sequences[s].label.c_str(), result.sequences[s].frames,
                    outcomes[item].stats.seconds);
      progress(line);
    }
  });
  result.track_seconds = seconds_since(track_start);
  for (std::size_t v = 0; v < variants.size(); ++v) {
    VariantResult vr;
    vr.variant = variants[v];
    for (std::size_t s = 0; s < num_seq; ++s) {
      RunOutcome& o = outcomes[v * num_seq + s];
      if (!o.status.is_ok()) return o.status;
      add_outcome(vr, o);
    }
    result.variants.push_back(std::move(vr));
  }

  if (options.detection) {
    const auto detect_start = Clock::now();
    std::vector<std::pair<std::string, detect::DetectorConfig>> backends;
    detect::DetectorConfig file = base.detect;
    file.backend = detect::Backend::kFile;
    backends.emplace_back("file (simulated det.txt)", file);
    detect::DetectorConfig classic = base.detect;
    classic.backend = detect::Backend::kClassic;
    backends.emplace_back("classic (no network)", classic);
    std::error_code ec;
    if (!base.detect.onnx.model_path.empty() && std::filesystem::exists(base.detect.onnx.model_path, ec)) {
      detect::DetectorConfig onnx = base.detect;
      onnx.backend = detect::Backend::kOnnx;
      backends.emplace_back("onnx (" + std::filesystem::path(onnx.onnx.model_path).filename().string() + ")",
                            onnx);
    } else {
      result.notes.push_back(
          "onnx backend not scored: no model configured in detect.yaml (detect.onnx.model)");
    }
    std::vector<Expected<std::vector<FrameDetectionList>>> lists(
        backends.size() * num_seq,
        Expected<std::vector<FrameDetectionList>>(Status(StatusCode::kInternal, "")));
    parallel_for(lists.size(), options.jobs, [&](std::size_t item) {
      lists[item] = detect_sequence(result.sequences[item % num_seq], backends[item / num_seq].second);
      if (progress) {
        const std::lock_guard<std::mutex> lock(mutex);
        progress("detection " + backends[item / num_seq].first + " " +
                 result.sequences[item % num_seq].label);
      }
    });
    std::vector<const SequenceTruth*> truths;
    for (const auto& s : result.sequences)
      truths.push_back(&s.truth);
    for (std::size_t b = 0; b < backends.size(); ++b) {
      std::vector<std::vector<FrameDetectionList>> per_seq;
      for (std::size_t s = 0; s < num_seq; ++s) {
        auto& l = lists[b * num_seq + s];
        if (!l) return l.status();
        per_seq.push_back(std::move(*l));
      }
      // The classic backend gives every box its one configured class; the others report the class found.
      const bool class_aware = backends[b].second.backend != detect::Backend::kClassic;
      result.detection.push_back(score_detections(backends[b].first, truths, per_seq, class_aware));
    }
    result.detect_seconds = seconds_since(detect_start);
  }
  return result;
}

std::vector<TrackingRow> tracking_rows(const BenchResult& result, bool ablations,
                                       const ConditionGroup* group) {
  std::vector<const SequenceMetrics*> parts;
  std::map<std::string, TrackingScores> by_name;
  std::vector<TrackingRow> rows;
  const auto in_group = [&](std::size_t s) {
    if (group == nullptr) return true;
    const auto& g = result.sequences[s].groups;
    return std::find(g.begin(), g.end(), *group) != g.end();
  };
  for (const auto& v : result.variants) {
    parts.clear();
    for (std::size_t s = 0; s < v.per_sequence.size(); ++s) {
      if (in_group(s)) parts.push_back(&v.per_sequence[s]);
    }
    if (parts.empty()) continue;
    by_name[v.variant.name] = scores_of(combine(parts));
  }
  for (const auto& v : result.variants) {
    const std::string& name = v.variant.name;
    const auto ends_with = [&name](const std::string& tail) {
      return name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
    };
    // The ablation table also shows what its rows are measured against: ByteTrack with and without RCM,
    // and every tracker's full fusion.
    const bool main_row = name == "bytetrack" || name == "bytetrack+rcm" || ends_with("+fusion");
    if (ablations ? !(v.variant.ablation || main_row) : v.variant.ablation) continue;
    const auto it = by_name.find(name);
    if (it == by_name.end()) continue;
    TrackingRow row;
    row.label = v.variant.label;
    if (ablations && !v.variant.ablation) {
      row.label = tracker_label(v.variant.kind) + (ends_with("+fusion") ? " + fusion"
                                                   : ends_with("+rcm")  ? " + RCM"
                                                                        : "");
    }
    row.modalities = v.variant.rcm && v.variant.use_radar ? "C + R" : "C";
    row.scores = it->second;
    const auto base = by_name.find(v.variant.baseline);
    if (!v.variant.baseline.empty() && base != by_name.end()) {
      row.has_baseline = true;
      row.baseline = base->second;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace usvt::bench
