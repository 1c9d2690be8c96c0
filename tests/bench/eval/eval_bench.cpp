// Speed of the scipy-exact assignment solver and of the full TrackEval-exact evaluation on synthetic
// sequences.
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "usvt/eval/trackeval.hpp"
#include "usvt/geometry/assignment.hpp"

namespace {

// Square cost matrices of IoU-like values on a coarse grid (many ties), fixed seed.
void BM_LinearSumAssignment(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> value(0, 8);
  std::vector<double> cost(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (double& c : cost)
    c = -value(rng) / 8.0;
  usvt::geometry::LinearSumAssignmentSolver solver;
  usvt::geometry::Assignment out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(cost.data(), n, n, false, out).is_ok());
    benchmark::DoNotOptimize(out.col_indices.data());
  }
}
BENCHMARK(BM_LinearSumAssignment)->Arg(10)->Arg(20)->Arg(50)->Arg(200);

// `objects` gt tracks moving over `frames` frames; the tracker sees each with jitter, misses 10 %, switches
// ids now and then and adds false positives.
usvt::eval::SequenceInput synthetic_sequence(int index, int frames, int objects) {
  std::mt19937 rng(static_cast<unsigned>(1000 + index));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  usvt::eval::SequenceInput s;
  s.name = "seq" + std::to_string(index);
  s.num_frames = frames;
  s.gt.frames.resize(static_cast<std::size_t>(frames));
  s.tracker.frames.resize(static_cast<std::size_t>(frames));
  std::vector<int> tracker_id(static_cast<std::size_t>(objects));
  int next_id = 1;
  for (int& id : tracker_id)
    id = next_id++;
  auto add = [](usvt::eval::MotFrame& f, int id, int cls, const usvt::BoxTlwh& b) {
    f.ids.push_back(id);
    f.classes.push_back(cls);
    f.boxes.push_back(b);
    f.zero_marked.push_back(1);
    f.confidences.push_back(0.9);
    f.lines.push_back(0);
  };
  for (int t = 0; t < frames; ++t) {
    auto& gt = s.gt.frames[static_cast<std::size_t>(t)];
    auto& tr = s.tracker.frames[static_cast<std::size_t>(t)];
    for (int o = 0; o < objects; ++o) {
      const usvt::BoxTlwh box{40.0 * o + t * 0.5, 30.0 + 10.0 * (o % 5), 40, 30};
      add(gt, o + 1, 1, box);
      if (unit(rng) < 0.1) continue;
      if (unit(rng) < 0.002) tracker_id[static_cast<std::size_t>(o)] = next_id++;
      add(tr, tracker_id[static_cast<std::size_t>(o)], 1,
          usvt::BoxTlwh{box.left + 4 * (unit(rng) - 0.5), box.top + 4 * (unit(rng) - 0.5), 40, 30});
    }
    if (unit(rng) < 0.5) add(tr, next_id++, 1, usvt::BoxTlwh{1000 * unit(rng), 500 * unit(rng), 30, 30});
  }
  return s;
}

void BM_EvaluateSequences(benchmark::State& state) {
  const int sequences = static_cast<int>(state.range(0));
  const int frames = static_cast<int>(state.range(1));
  const int objects = static_cast<int>(state.range(2));
  std::vector<usvt::eval::SequenceInput> input;
  for (int k = 0; k < sequences; ++k)
    input.push_back(synthetic_sequence(k, frames, objects));
  const usvt::eval::ClassScheme scheme = usvt::eval::mot_challenge_scheme();
  for (auto _ : state) {
    auto result = usvt::eval::evaluate(input, scheme, {});
    benchmark::DoNotOptimize(result.has_value());
  }
  state.counters["gt_boxes"] = static_cast<double>(sequences) * frames * objects;
}
BENCHMARK(BM_EvaluateSequences)->Args({1, 1500, 20})->Args({12, 1500, 20})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
