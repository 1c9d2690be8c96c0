#pragma once
// Small helpers for the command lines of the stage processes.

#include <cstring>
#include <initializer_list>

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

}  // namespace usvt::cli
