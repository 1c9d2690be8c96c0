#pragma once
// Loading a stage process's YAML configuration: read it with the stage library's loader, reject unknown keys
// (every problem with file:line), and log the effective configuration once.
//
//   auto config = usvt::dds::load_stage_config(options.config, [](config::ConfigReader& r) {
//     return load_cluster_config(r, "cluster");   // T or Expected<T>
//   });
//   if (!config) { logger.error("{}", config.status().to_string()); return 2; }

#include <string>
#include <type_traits>
#include <utility>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/common/status.hpp"

namespace usvt::dds {

namespace detail {
template <typename T>
struct ConfigResult {
  using type = T;
};
template <typename T>
struct ConfigResult<Expected<T>> {
  using type = T;
};
}  // namespace detail

template <typename Load>
auto load_stage_config(const std::string& path, Load&& load) {
  using Result = std::decay_t<decltype(load(std::declval<config::ConfigReader&>()))>;
  using T = typename detail::ConfigResult<Result>::type;
  auto reader = config::ConfigReader::from_file(path);
  if (!reader) return Expected<T>(reader.status());
  Expected<T> value(load(*reader));
  if (const Status finished = reader->finish(); !finished.is_ok()) return Expected<T>(finished);
  if (value) log::get().info("effective configuration:\n{}", reader->effective_yaml());
  return value;
}

}  // namespace usvt::dds
