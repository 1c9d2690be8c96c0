#pragma once
// usvt-cluster offline mode: one radar CSV in, one label per point (input order) out, optional feature CSV.

#include <string>

#include "usvt/cluster/cluster_config.hpp"
#include "usvt/common/status.hpp"

namespace usvt::cluster::app {

struct OfflineOptions {
  std::string input_csv;
  std::string labels_csv;
  std::string features_csv;  // empty: not written
};

[[nodiscard]] Status run_offline(const OfflineOptions& options, const ClusterConfig& config);

}  // namespace usvt::cluster::app
