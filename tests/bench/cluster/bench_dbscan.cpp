// DBSCAN time per scan at 1k / 10k / 100k points: usvt::cluster::dbscan vs a PCL KdTreeFLANN neighbourhood
// variant vs a brute-force O(n^2) baseline, on the same synthetic scans, in one run.
#include <benchmark/benchmark.h>

#include <map>

#include "synthetic_scan.hpp"
#include "usvt/cluster/baselines.hpp"
#include "usvt/cluster/dbscan.hpp"

namespace {

using usvt::cluster::DbscanParams;
using usvt::cluster::FeatureMatrix;

// A scan of n points: 15% target returns on n / 150 targets, the rest water clutter (radar-like density).
const FeatureMatrix& scan(std::size_t n) {
  static std::map<std::size_t, FeatureMatrix> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  const int targets = std::max(1, static_cast<int>(n / 150));
  const int target_points = static_cast<int>(n * 0.15) / targets;
  const int clutter = static_cast<int>(n) - targets * target_points;
  auto points = usvt::cluster::bench::synthetic_scan(7 + n, targets, target_points, clutter);
  FeatureMatrix f;
  f.dims = 3;
  for (std::size_t i = 0; i < n && i < points.size(); ++i) {
    f.values.insert(f.values.end(), {points[i].x_m, points[i].y_m, 0.5 * points[i].z_m});
  }
  return cache.emplace(n, std::move(f)).first->second;
}

const DbscanParams kParams{1.5, 3};

void BM_UsvtDbscan(benchmark::State& state) {
  const FeatureMatrix& f = scan(static_cast<std::size_t>(state.range(0)));
  int clusters = 0;
  for (auto _ : state) {
    auto r = usvt::cluster::dbscan(f, kParams);
    clusters = r.num_clusters;
    benchmark::DoNotOptimize(r.labels.data());
  }
  state.counters["clusters"] = clusters;
  state.SetComplexityN(state.range(0));
}

void BM_PclKdTreeDbscan(benchmark::State& state) {
  const FeatureMatrix& f = scan(static_cast<std::size_t>(state.range(0)));
  int clusters = 0;
  for (auto _ : state) {
    auto r = usvt::cluster::baseline::dbscan_pcl_kdtree(f, kParams);
    clusters = r.num_clusters;
    benchmark::DoNotOptimize(r.labels.data());
  }
  state.counters["clusters"] = clusters;
}

void BM_BruteForceDbscan(benchmark::State& state) {
  const FeatureMatrix& f = scan(static_cast<std::size_t>(state.range(0)));
  int clusters = 0;
  for (auto _ : state) {
    auto r = usvt::cluster::baseline::dbscan_brute_force(f, kParams);
    clusters = r.num_clusters;
    benchmark::DoNotOptimize(r.labels.data());
  }
  state.counters["clusters"] = clusters;
}

void BM_UsvtDbscanSklearnTree(benchmark::State& state) {
  const FeatureMatrix& f = scan(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    auto r = usvt::cluster::dbscan_with(f, kParams, usvt::cluster::NeighbourSearch::kSklearnKdTree);
    benchmark::DoNotOptimize(r.labels.data());
  }
}

}  // namespace

BENCHMARK(BM_UsvtDbscan)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UsvtDbscanSklearnTree)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclKdTreeDbscan)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BruteForceDbscan)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BruteForceDbscan)->Arg(100000)->Iterations(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
