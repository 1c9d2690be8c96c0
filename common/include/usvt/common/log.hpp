#pragma once
// One named spdlog logger per process.

#include <memory>
#include <string>

#include <spdlog/spdlog.h>

namespace usvt::log {

// Creates the process logger (stderr, "[time] [name] [level] msg") and makes it the default. Call once in
// main(). level: trace, debug, info, warn, error, critical, off. Unknown names fall back to info with a
// warning.
std::shared_ptr<spdlog::logger> init(const std::string& process_name, const std::string& level = "info");

// The process logger (a default "usvt" logger if init() was not called, e.g. in tests).
spdlog::logger& get();

}  // namespace usvt::log
