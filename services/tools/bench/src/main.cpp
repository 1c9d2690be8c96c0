// usvt-bench: the paper's Table IV (tracking, with and without RCM, plus RCM ablations) and Table III
// (detection) on the simulated suite, in one process. Progress and timing on stderr; the results page on
// stdout and in <out>/results.md (and --write-docs FILE).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "usvt/bench/bench.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/eval/report.hpp"
#include "usvt/runtime/allocator.hpp"
#include "usvt/runtime/exit_codes.hpp"

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-bench")) return 0;
  (void)usvt::runtime::keep_large_allocations_in_heap();  // as every stage process does
  CLI::App app{"usvt-bench: Tables III/IV of the paper on the simulator suite"};
  usvt::bench::BenchOptions options;
  std::string config_dir = "deploy/config", write_docs, chart, log_level = "warn";
  std::vector<std::string> notes;
  bool no_detection = false;
  app.add_option("--suite", options.suite, "standard, mini or fusion")->capture_default_str();
  app.add_option("--seed", options.seed, "simulator seed")->capture_default_str();
  app.add_option("--seeds", options.seeds, "several seeds pooled (e.g. --seeds 4,5); data under DATA/seed<N>")
      ->delimiter(',');
  app.add_option("--split", options.split, "the half evaluated: test, or train to choose parameters")
      ->capture_default_str();
  app.add_option("--data", options.data_dir,
                 "dataset folder: reused when it holds the suite, else generated");
  app.add_option("--out", options.out_dir, "output folder (tracks, results.md, chart)");
  app.add_option("--jobs", options.jobs, "worker threads")->capture_default_str();
  app.add_option("--config-dir", config_dir, "pipeline configuration folder")->capture_default_str();
  app.add_option("--write-docs", write_docs,
                 "also write the results page here (chart into images/ beside it)");
  app.add_option("--chart", chart, "chart PNG path (default: beside the results page)");
  app.add_option("--variant", options.only, "run only these variants (e.g. bytetrack bytetrack+rcm)");
  app.add_option("--note", notes, "a line for the results page (e.g. which code state was measured)");
  app.add_flag("--no-detection", no_detection, "skip the detection table");
  app.add_option("--log-level", log_level)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  auto& logger = *usvt::log::init("usvt-bench", log_level);
  options.detection = !no_detection;
  if (options.jobs < 1) {
    logger.error("--jobs must be >= 1, got {}", options.jobs);
    return usvt::runtime::kExitUsage;
  }
  if (options.out_dir.empty()) options.out_dir = "out/bench-" + options.suite;
  if (options.data_dir.empty())
    options.data_dir =
        options.out_dir +
        (options.seeds.size() > 1 ? std::string("/data") : "/data-seed" + std::to_string(options.seed));
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) {
    logger.error("cannot create {}: {}", options.out_dir, ec.message());
    return usvt::runtime::kExitUsage;
  }

  auto base = usvt::pipeline::load_pipeline_config(config_dir);
  if (!base) {
    logger.error("{}", base.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  const auto started = std::chrono::steady_clock::now();
  const auto progress = [&](const std::string& line) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::fprintf(stderr, "%7.1f s  %s\n", t, line.c_str());
    std::fflush(stderr);
  };
  auto result = usvt::bench::run_benchmark(options, *base, progress);
  if (!result) {
    logger.error("{}", result.status().to_string());
    return usvt::runtime::kExitFailure;
  }

  std::string command = "usvt-bench --suite " + options.suite;
  if (options.seeds.size() > 1) {
    command += " --seeds ";
    for (std::size_t k = 0; k < options.seeds.size(); ++k)
      command += (k == 0 ? "" : ",") + std::to_string(options.seeds[k]);
  } else {
    command += " --seed " + std::to_string(options.seed);
  }
  if (options.split != "test") command += " --split " + options.split;
  if (no_detection) command += " --no-detection";
  std::string page_path = options.out_dir + "/results.md";
  std::string chart_link = "bench_tracking.png";
  std::string chart_path = options.out_dir + "/" + chart_link;
  if (!write_docs.empty()) {
    command += " --write-docs " + write_docs;
    const auto dir = std::filesystem::path(write_docs).parent_path();
    chart_link = "images/bench_tracking.png";
    chart_path = (dir / chart_link).string();
    std::filesystem::create_directories(dir / "images", ec);
  }
  if (!chart.empty()) {
    command += " --chart " + chart;
    chart_path = chart;
    // The page links the chart relative to where the page is written.
    const auto page_dir = std::filesystem::path(write_docs.empty() ? page_path : write_docs).parent_path();
    chart_link = std::filesystem::relative(chart, page_dir.empty() ? "." : page_dir, ec).string();
    if (ec || chart_link.empty()) chart_link = std::filesystem::path(chart).filename().string();
  }
  if (auto s = usvt::bench::write_chart_png(*result, chart_path); !s.is_ok()) {
    logger.error("{}", s.to_string());
    return usvt::runtime::kExitFailure;
  }
  for (const auto& n : notes)
    result->notes.push_back(n);
  const std::string page = usvt::bench::format_results_markdown(*result, chart_link, command);
  for (const auto& path : {page_path, write_docs}) {
    if (path.empty()) continue;
    if (auto s = usvt::eval::write_text_file(path, page); !s.is_ok()) {
      logger.error("{}", s.to_string());
      return usvt::runtime::kExitFailure;
    }
  }
  std::fwrite(page.data(), 1, page.size(), stdout);

  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  char timing[512];
  std::snprintf(
      timing, sizeof timing,
      "suite %s seed %llu, %d jobs: %s %.1f s, tracking runs %.1f s, detection %.1f s, total %.1f s\n",
      options.suite.c_str(), static_cast<unsigned long long>(options.seed), options.jobs,
      result->generated ? "generation" : "reuse check", result->generate_seconds, result->track_seconds,
      result->detect_seconds, total);
  std::fputs(timing, stderr);
  std::ofstream(options.out_dir + "/timing.txt") << timing;
  std::fprintf(stderr, "results: %s%s%s, chart: %s\n", page_path.c_str(), write_docs.empty() ? "" : " and ",
               write_docs.c_str(), chart_path.c_str());
  return 0;
}
