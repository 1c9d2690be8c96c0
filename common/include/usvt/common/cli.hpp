#pragma once
// Small helpers for the command lines of the stage processes.

#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <utility>

#include "usvt/common/version.hpp"

namespace usvt::cli {

// True if any of `names` ("--det", ...) is among the arguments, alone or as "--det=...". The stage
// executables use it to choose between their offline mode (over files) and their DDS process mode.
inline bool has_option(int argc, char** argv, std::initializer_list<const char*> names) {
  for (int i = 1; i < argc; ++i) {
    for (const char* name : names) {
      const std::size_t n = std::strlen(name);
      if (std::strncmp(argv[i], name, n) == 0 && (argv[i][n] == '\0' || argv[i][n] == '=')) return true;
    }
  }
  return false;
}

// "--version" anywhere among the arguments: prints "<tool> <version>" on stdout and returns true (main then
// returns 0). Every executable calls it first.
inline bool print_version_if_requested(int argc, char** argv, const char* tool) {
  if (!has_option(argc, argv, {"--version"})) return false;
  std::printf("%s %s\n", tool, usvt::version());
  return true;
}

// True when --help or -h is among the arguments.
inline bool help_requested(int argc, char** argv) {
  return has_option(argc, argv, {"--help", "-h"});
}

// --help of a stage executable with two modes: the offline mode's help (`app`, a CLI::App not yet parsed),
// then the DDS process's, which `run_dds` prints (it parses the same --help itself and returns 0).
// `selector` names the options that choose the offline mode.
template <typename App, typename RunDds>
int print_two_mode_help(App& app, char** argv, const char* selector, RunDds&& run_dds) {
  if (app.get_name().empty()) app.name(argv[0]);
  std::printf("Two modes: offline over files when %s is given, otherwise the DDS stage process.\n\n",
              selector);
  std::printf("== Offline mode (%s) ==\n%s\n", selector, app.help().c_str());
  std::printf("== DDS mode (without %s) ==\n", selector);
  std::fflush(stdout);
  return std::forward<RunDds>(run_dds)();
}

}  // namespace usvt::cli
