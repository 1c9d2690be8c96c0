// usvt-cluster: radar DBSCAN clustering. Offline mode (--input) clusters one radar CSV; the DDS mode (synced
// frames in, clusters out) is a second mode beside it, chosen when --input is absent.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "dds_node.hpp"
#include "offline_mode.hpp"
#include "usvt/cluster/cluster_config.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace {

usvt::Expected<std::vector<double>> parse_weights(const std::string& text) {
  std::vector<double> weights;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      weights.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return usvt::error(usvt::StatusCode::kInvalidArgument, "--weights: '" + item + "' is not a number");
    }
  }
  if (weights.size() != 3 && weights.size() != 4) {
    return usvt::error(usvt::StatusCode::kInvalidArgument, "--weights: expected x,y,z or x,y,z,v");
  }
  return weights;
}

// The configuration of --config (its 'cluster' section, every key checked), or without one the library's
// offline defaults (the DBSCAN settings of deploy/config/cluster.yaml, no pre-filter).
usvt::Expected<usvt::cluster::ClusterConfig> load_config(const std::string& path) {
  if (path.empty()) return usvt::cluster::offline_defaults();
  auto reader = usvt::config::ConfigReader::from_file(path);
  if (!reader) return reader.status();
  auto config = usvt::cluster::load_cluster_config(*reader, "cluster");
  if (!config) return config.status();
  USVT_RETURN_IF_ERROR(reader->finish());
  return config;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-cluster")) return 0;
  // Offline mode over files when --input is given; otherwise the DDS process.
  const bool help = usvt::cli::help_requested(argc, argv);
  if (!help && !usvt::cli::has_option(argc, argv, {"--input"}))
    return usvt::cluster::run_dds_node(argc, argv);
  CLI::App app{"usvt-cluster: DBSCAN clustering of 4D radar points (scikit-learn's DBSCAN semantics)"};
  usvt::cluster::app::OfflineOptions offline;
  std::string config_path, weights_text, velocity_text, log_level = "info";
  double eps = 0.0;
  long min_points = 0;
  app.add_option("--input", offline.input_csv, "radar CSV (USVTrack format): offline mode");
  app.add_option("--output", offline.labels_csv,
                 "labels file: one DBSCAN label per input row, -1 = noise/filtered");
  app.add_option("--features", offline.features_csv, "per-cluster features CSV");
  app.add_option("--config", config_path, "YAML with a 'cluster' section (deploy/config/cluster.yaml)");
  auto* eps_opt = app.add_option("--eps", eps, "DBSCAN eps in the weighted feature space");
  auto* min_opt = app.add_option("--min-points", min_points, "DBSCAN min_samples (the point itself counts)");
  app.add_option("--weights", weights_text, "feature weights x,y,z[,v]");
  app.add_option("--velocity", velocity_text, "velocity feature: none, comp or doppler");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  if (help) {
    return usvt::cli::print_two_mode_help(app, argv, "--input",
                                          [&] { return usvt::cluster::run_dds_node(argc, argv); });
  }
  CLI11_PARSE(app, argc, argv);
  auto& logger = *usvt::log::init("usvt-cluster", log_level);

  auto config = load_config(config_path);
  if (!config) {
    logger.error("{}", config.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  // Command-line overrides, validated like the configuration keys.
  if (eps_opt->count() > 0) {
    if (!(eps > 0.0)) {
      logger.error("--eps must be > 0 (got {})", eps);
      return usvt::runtime::kExitUsage;
    }
    config->dbscan.eps = eps;
  }
  if (min_opt->count() > 0) {
    if (min_points < 1) {
      logger.error("--min-points must be >= 1 (got {})", min_points);
      return usvt::runtime::kExitUsage;
    }
    config->dbscan.min_samples = static_cast<std::size_t>(min_points);
  }
  if (!weights_text.empty()) {
    auto weights = parse_weights(weights_text);
    if (!weights) {
      logger.error("{}", weights.status().to_string());
      return usvt::runtime::kExitUsage;
    }
    config->features.weight_x = (*weights)[0];
    config->features.weight_y = (*weights)[1];
    config->features.weight_z = (*weights)[2];
    if (weights->size() == 4) {
      config->features.weight_velocity = (*weights)[3];
      if (config->features.velocity == usvt::cluster::VelocityFeature::kNone && velocity_text.empty()) {
        config->features.velocity = usvt::cluster::VelocityFeature::kCompensated;
      }
    }
  }
  if (!velocity_text.empty()) {
    const auto velocity = usvt::cluster::velocity_feature_from_string(velocity_text);
    if (!velocity) {
      logger.error("--velocity must be none, comp or doppler (got '{}')", velocity_text);
      return usvt::runtime::kExitUsage;
    }
    config->features.velocity = *velocity;
  }
  logger.info("eps {} min_points {} weights {},{},{} velocity {} (weight {})", config->dbscan.eps,
              config->dbscan.min_samples, config->features.weight_x, config->features.weight_y,
              config->features.weight_z, usvt::cluster::to_string(config->features.velocity),
              config->features.weight_velocity);

  if (offline.input_csv.empty()) {
    logger.error("no --input given: the DDS mode of usvt-cluster is not part of this build");
    return usvt::runtime::kExitUsage;
  }
  if (offline.labels_csv.empty()) {
    logger.error("--output is required with --input");
    return usvt::runtime::kExitUsage;
  }
  if (auto st = usvt::cluster::app::run_offline(offline, *config); !st.is_ok()) {
    logger.error("{}", st.to_string());
    return usvt::runtime::kExitFailure;
  }
  return 0;
}
