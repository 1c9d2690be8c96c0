#include "usvt/common/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace usvt::log {

std::shared_ptr<spdlog::logger> init(const std::string& process_name, const std::string& level) {
  auto logger = spdlog::get(process_name);
  if (!logger) logger = spdlog::stderr_color_mt(process_name);
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%n] [%^%l%$] %v");
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    logger->set_level(spdlog::level::info);
    logger->warn("unknown log level '{}', using info", level);
  } else {
    logger->set_level(parsed);
  }
  spdlog::set_default_logger(logger);
  return logger;
}

spdlog::logger& get() {
  auto logger = spdlog::default_logger_raw();
  return *logger;
}

}  // namespace usvt::log
