// Parse and format speed of the dataset readers on synthetic files of realistic size.
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/radar_csv.hpp"

namespace {

usvt::RadarScan make_scan(std::size_t points) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> unit(-1.0F, 1.0F);
  usvt::RadarScan scan;
  scan.stamp_ns = 1669876543123456789LL;
  for (std::size_t i = 0; i < points; ++i) {
    usvt::RadarPoint p;
    p.range_m = 100.0F + 99.0F * unit(rng);
    p.doppler_mps = 5.0F * unit(rng);
    p.azimuth_deg = 55.0F * unit(rng);
    p.elevation_deg = 22.0F * unit(rng);
    p.power_db = 15.0F + 10.0F * unit(rng);
    p.x_m = p.range_m * 0.9F;
    p.y_m = 30.0F * unit(rng);
    p.z_m = 2.0F * unit(rng);
    p.comp_height_m = 1.5F * unit(rng);
    p.comp_velocity_mps = 3.0F * unit(rng);
    p.u_px = 960.0F + 900.0F * unit(rng);
    p.v_px = 540.0F + 500.0F * unit(rng);
    p.label = static_cast<std::int16_t>(i % 3);
    p.instance = static_cast<std::int32_t>(i % 7);
    p.flags = usvt::kPointHasCompHeight | usvt::kPointHasCompVelocity | usvt::kPointHasUv |
              usvt::kPointHasLabel | usvt::kPointHasInstance;
    scan.points.push_back(p);
  }
  return scan;
}

void BM_ParseRadarCsv(benchmark::State& state) {
  const std::string text =
      usvt::dataset::format_radar_csv(make_scan(static_cast<std::size_t>(state.range(0))));
  for (auto _ : state) {
    usvt::dataset::ParseReport report;
    auto scan = usvt::dataset::parse_radar_csv(text, "000001.csv", {}, &report);
    benchmark::DoNotOptimize(scan);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(text.size()));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ParseRadarCsv)->Arg(5000)->Unit(benchmark::kMicrosecond);

void BM_FormatRadarCsv(benchmark::State& state) {
  const usvt::RadarScan scan = make_scan(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    std::string text = usvt::dataset::format_radar_csv(scan);
    benchmark::DoNotOptimize(text);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FormatRadarCsv)->Arg(5000)->Unit(benchmark::kMicrosecond);

void BM_ParseGt(benchmark::State& state) {
  std::vector<usvt::dataset::GtRow> rows;
  for (int i = 0; i < state.range(0); ++i) {
    rows.push_back({static_cast<std::uint32_t>(1 + i / 5),
                    i % 5,
                    {100.0 + i % 1000, 200.5, 64.0, 48.25},
                    true,
                    i % 3,
                    0.75});
  }
  const std::string text = usvt::dataset::format_gt(rows);
  for (auto _ : state) {
    usvt::dataset::ParseReport report;
    auto gt = usvt::dataset::parse_gt(text, "gt.txt", usvt::dataset::ClassNumbering::kOneBased, &report);
    benchmark::DoNotOptimize(gt);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ParseGt)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
