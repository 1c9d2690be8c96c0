#include "usvt/launch/pipeline_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>

#include "usvt/common/config.hpp"

namespace usvt::launch {

const char* to_string(RestartPolicy policy) {
  switch (policy) {
    case RestartPolicy::kNever:
      return "never";
    case RestartPolicy::kOnFailure:
      return "on-failure";
    case RestartPolicy::kAlways:
      return "always";
  }
  return "?";
}

Expected<std::string> expand(const std::string& text, const Variables& variables, const std::string& where) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '{') {
      out += text[i];
      continue;
    }
    const std::size_t close = text.find('}', i + 1);
    if (close == std::string::npos) {
      return error(StatusCode::kInvalidArgument, where + ": unclosed '{' in '" + text + "'");
    }
    const std::string name = text.substr(i + 1, close - i - 1);
    const auto it = variables.find(name);
    if (it == variables.end()) {
      std::string known;
      for (const auto& [key, value] : variables)
        known += (known.empty() ? "" : ", ") + key;
      return error(StatusCode::kInvalidArgument,
                   where + ": unknown variable {" + name + "} (known: " + known + "; set more with --var)");
    }
    out += it->second;
    i = close;
  }
  return out;
}

namespace {

Expected<std::vector<std::string>> expand_all(const std::vector<std::string>& items,
                                              const Variables& variables, const std::string& where) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    auto value = expand(items[i], variables, where + "[" + std::to_string(i) + "]");
    if (!value) return value.status();
    out.push_back(std::move(*value));
  }
  return out;
}

}  // namespace

Expected<PipelineSpec> parse_pipeline(const std::string& yaml_text, const std::string& source,
                                      const Variables& variables) {
  auto reader = config::ConfigReader::from_string(yaml_text, source);
  if (!reader) return reader.status();
  auto& r = *reader;
  PipelineSpec spec;
  spec.source = source;
  // Defaults for variables the command line did not set ("NAME=VALUE" items).
  Variables merged = variables;
  for (const auto& item : r.optional<std::vector<std::string>>("launch.defaults", {})) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      r.reject("launch.defaults", "item '" + item + "' is not NAME=VALUE");
      continue;
    }
    merged.emplace(item.substr(0, eq), item.substr(eq + 1));
  }
  const auto order = r.required<std::vector<std::string>>("launch.order");
  const auto common = r.optional<std::vector<std::string>>("launch.common_args", {});
  spec.stop_timeout_s = r.optional<double>("launch.stop_timeout_s", spec.stop_timeout_s);
  spec.restart_backoff_s = r.optional<double>("launch.restart_backoff_s", spec.restart_backoff_s);
  spec.restart_backoff_max_s = r.optional<double>("launch.restart_backoff_max_s", spec.restart_backoff_max_s);
  spec.max_restarts = r.optional<unsigned>("launch.max_restarts", spec.max_restarts);
  spec.stable_after_s = r.optional<double>("launch.stable_after_s", spec.stable_after_s);
  spec.health_period_s = r.optional<double>("launch.health_period_s", spec.health_period_s);
  if (spec.stop_timeout_s <= 0) r.reject("launch.stop_timeout_s", "must be > 0");
  if (spec.restart_backoff_s < 0) r.reject("launch.restart_backoff_s", "must be >= 0");
  if (spec.restart_backoff_max_s < spec.restart_backoff_s) {
    r.reject("launch.restart_backoff_max_s", "must be >= launch.restart_backoff_s");
  }
  if (spec.health_period_s < 0) r.reject("launch.health_period_s", "must be >= 0 (0: no table)");
  if (order.empty() && r.has("launch.order")) r.reject("launch.order", "names no stage");

  auto common_args = expand_all(common, merged, source + ": launch.common_args");
  std::set<std::string> seen;
  std::vector<std::string> problems;
  if (!common_args) problems.push_back(common_args.status().message());
  for (const auto& name : order) {
    const std::string at = "launch.stages." + name;
    if (!seen.insert(name).second) {
      r.reject("launch.order", "names stage '" + name + "' twice");
      continue;
    }
    if (!r.has(at)) {
      r.reject("launch.order", "names stage '" + name + "' but " + at + " does not exist");
      continue;
    }
    StageSpec stage;
    stage.name = name;
    const auto command = r.required<std::vector<std::string>>(at + ".command");
    if (command.empty() && r.has(at + ".command")) r.reject(at + ".command", "is empty");
    const auto restart = r.optional<std::string>(at + ".restart", "on-failure");
    if (restart == "never") {
      stage.restart = RestartPolicy::kNever;
    } else if (restart == "on-failure") {
      stage.restart = RestartPolicy::kOnFailure;
    } else if (restart == "always") {
      stage.restart = RestartPolicy::kAlways;
    } else {
      r.reject(at + ".restart", "'" + restart + "' is not one of never, on-failure, always");
    }
    stage.optional = r.optional<bool>(at + ".optional", false);
    const bool with_common = r.optional<bool>(at + ".common_args", true);
    auto expanded = expand_all(command, merged, source + ": " + at + ".command");
    if (!expanded) {
      problems.push_back(expanded.status().message());
      continue;
    }
    stage.command = std::move(*expanded);
    if (with_common && common_args) {
      stage.command.insert(stage.command.end(), common_args->begin(), common_args->end());
    }
    spec.stages.push_back(std::move(stage));
  }
  const Status finished = r.finish();
  if (!finished.is_ok()) problems.insert(problems.begin(), finished.message());
  if (!problems.empty()) {
    std::string all;
    for (const auto& p : problems)
      all += (all.empty() ? "" : "; ") + p;
    return error(StatusCode::kInvalidArgument, all);
  }
  return spec;
}

Expected<PipelineSpec> load_pipeline_file(const std::string& path, const Variables& variables) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    return error(StatusCode::kNotFound, path + ": cannot open the pipeline file: " + std::strerror(errno));
  }
  std::string text;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0)
    text.append(buffer, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return error(StatusCode::kIoError, path + ": read error");
  return parse_pipeline(text, path, variables);
}

}  // namespace usvt::launch
