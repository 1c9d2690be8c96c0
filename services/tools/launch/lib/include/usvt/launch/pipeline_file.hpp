#pragma once
// The pipeline file of usvt-launch (deploy/pipeline.yaml): which stage processes to start, in which order,
// with which command line, and how to restart them. Values may use {name} placeholders filled from variables.
//
//   launch:
//     order: [sync, detect, cluster, track, ingest]   # started in this order, stopped in reverse
//     common_args: [--dds-config, "{dds_config}", --domain, "{domain}"]
//     stages:
//       sync: {command: [usvt-sync, --config, "{config_dir}/sync.yaml"], restart: on-failure}

#include <map>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::launch {

enum class RestartPolicy { kNever, kOnFailure, kAlways };

struct StageSpec {
  std::string name;
  std::vector<std::string> command;  // argv, placeholders expanded, common_args appended
  RestartPolicy restart = RestartPolicy::kOnFailure;
  bool optional = false;  // its exit (even a failure it gave up on) does not stop the pipeline
};

struct PipelineSpec {
  std::string source;              // the file it came from
  std::vector<StageSpec> stages;   // start order
  double stop_timeout_s = 10.0;    // SIGTERM, then SIGKILL after this long
  double restart_backoff_s = 1.0;  // first restart delay; doubles per consecutive failure
  double restart_backoff_max_s = 10.0;
  unsigned max_restarts = 5;     // per stage; then the launcher gives up on it
  double stable_after_s = 10.0;  // a stage up this long has its consecutive-failure count reset
  double health_period_s = 2.0;  // terminal health table period
};

using Variables = std::map<std::string, std::string>;

// Replaces every {name} in `text` with variables[name]; an unknown name or an unclosed brace is an error
// that names `where`.
Expected<std::string> expand(const std::string& text, const Variables& variables, const std::string& where);

[[nodiscard]] Expected<PipelineSpec> load_pipeline_file(const std::string& path, const Variables& variables);
[[nodiscard]] Expected<PipelineSpec> parse_pipeline(const std::string& yaml_text, const std::string& source,
                                                    const Variables& variables);

[[nodiscard]] const char* to_string(RestartPolicy policy);

}  // namespace usvt::launch
