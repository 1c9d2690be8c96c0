#pragma once
// usvt-bench as a library: generates (or reuses) a simulated suite, runs the in-process pipeline
// (usvt::pipeline) on its test half for every tracker without and with RCM plus the RCM ablations, evaluates
// with usvt::eval, scores the detector backends, and formats the results (docs/results.md, a PNG chart).
// Results depend only on the suite, the seed and the configuration: work items run in any order on any
// number of threads and are stored in fixed slots.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "usvt/bench/conditions.hpp"
#include "usvt/bench/radar_error.hpp"
#include "usvt/bench/scoring.hpp"
#include "usvt/common/status.hpp"
#include "usvt/pipeline/runner.hpp"

namespace usvt::bench {

// One tracker configuration of the benchmark.
struct Variant {
  std::string name;   // short id: "bytetrack+rcm", "bytetrack+rcm/missing0.3"
  std::string label;  // table label
  track::TrackerKind kind = track::TrackerKind::kByteTrack;
  bool rcm = false;
  bool use_radar = true;
  bool ablation = false;
  std::string baseline;  // name of the variant the deltas are taken against ("" = none)
  std::function<void(track::TrackerConfig&)> adjust;  // applied after rcm.enabled is set
};

// The four trackers camera-only, with RCM and with fusion; the ByteTrack RCM ablations of docs/rcm.md; the
// fusion ablations of docs/fusion.md for every tracker.
std::vector<Variant> default_variants();

struct BenchOptions {
  std::string suite = "standard";
  std::uint64_t seed = 1;
  // Several seeds pooled (empty: `seed` alone); each seed's data under <data_dir>/seed<N>.
  std::vector<std::uint64_t> seeds;
  std::string split = "test";     // the half evaluated: test, or train (for choosing parameters)
  std::string data_dir;           // reused when it holds the suite's sequences, else generated there
  std::string out_dir;            // tracks/<variant>/<seq>.txt
  int jobs = 2;                   // worker threads over (variant, sequence) items
  bool detection = true;          // the Table III part (file and classic backends)
  bool write_tracks = true;       // MOT files of every run under out_dir
  std::vector<std::string> only;  // restrict to these variant names (empty: all)
  ConditionConfig conditions;
  int sim_threads = 2;
};

struct BenchSequence {
  dataset::SequencePaths paths;
  std::string label;  // the name shown and used for track files: the sequence, with "s<seed>-" when pooled
  std::uint64_t seed = 0;
  std::string preset;
  std::vector<ConditionGroup> groups;
  SequenceTruth truth;
  std::uint32_t frames = 0;
  RadarTruth radar_truth;               // gt/radar_truth.csv (simulated sequences)
  std::vector<dataset::GtRow> gt_rows;  // read only when radar_truth is present
};

struct VariantResult {
  Variant variant;
  std::vector<SequenceMetrics> per_sequence;  // in BenchResult::sequences order
  std::uint64_t track_rows = 0;
  std::uint64_t clusters = 0;
  std::uint64_t detections = 0;
  std::uint64_t problems = 0;  // replay errors and detector failures reported by the pipeline
  double seconds = 0.0;        // sum of the sequence runs (not part of the results page)
  RadarErrors radar_errors;    // fusion variants on sequences with radar truth
};

struct BenchResult {
  std::string suite;
  std::uint64_t seed = 0;
  std::vector<std::uint64_t> seeds;  // every seed pooled (seed alone when one)
  std::string split = "test";
  std::vector<BenchSequence> sequences;
  std::vector<VariantResult> variants;
  std::vector<DetectionScores> detection;
  std::vector<std::string> notes;  // e.g. "onnx: no model configured"
  double generate_seconds = 0.0, track_seconds = 0.0, detect_seconds = 0.0;
  bool generated = false;
};

// Called from worker threads (serialised by the caller's lock-free use: the library holds a mutex).
using ProgressSink = std::function<void(const std::string&)>;

// Generates the suite's test sequences into `data_dir` unless they are all there (each with seqinfo.ini,
// gt and usvt-sim.yaml). kInvalidArgument for an unknown suite.
[[nodiscard]] Expected<std::vector<BenchSequence>> prepare_suite(const BenchOptions& options, bool& generated,
                                                                 const ProgressSink& progress = {});

// Runs everything. `base` is the loaded deploy configuration (load_pipeline_config); the benchmark forces
// the file detector with camera motion only for BoT-SORT (the only user of it).
[[nodiscard]] Expected<BenchResult> run_benchmark(const BenchOptions& options,
                                                  const pipeline::PipelineConfig& base,
                                                  const ProgressSink& progress = {});

// Pieces of run_benchmark, also used by the tests.
[[nodiscard]] Expected<VariantResult> run_variant_on(const std::vector<BenchSequence>& sequences,
                                                     const Variant& variant,
                                                     const pipeline::PipelineConfig& base, int jobs,
                                                     const std::string& tracks_dir,
                                                     const ProgressSink& progress = {});

// The results page (markdown). `chart_path` is written into it as the image link (relative to the page).
std::string format_results_markdown(const BenchResult& result, const std::string& chart_path,
                                    const std::string& command_line);

// Grouped bar chart: HOTA and IDF1 per tracker, without and with RCM, all test sequences and per group.
// kIoError naming the path.
[[nodiscard]] Status write_chart_png(const BenchResult& result, const std::string& path);

// Table rows (main trackers or the ablations) combined over the sequences of `group` (all when null).
std::vector<TrackingRow> tracking_rows(const BenchResult& result, bool ablations,
                                       const ConditionGroup* group);

}  // namespace usvt::bench
