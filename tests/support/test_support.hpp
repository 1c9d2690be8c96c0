#pragma once
// Helpers shared by tests: the loopback Cyclone configuration, deterministic sample generators, child
// processes.

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "usvt/types/sensor.hpp"

namespace usvt::test {

// deploy/cyclonedds/loopback.xml in the source tree.
std::string loopback_config();

// A radar scan of `points` points with every field set from a seeded generator (same seed, same scan).
RadarScan make_radar_scan(std::uint64_t seed, std::size_t points);

// A child process started with fork/exec; killed (SIGKILL) and reaped on destruction if still running.
class ChildProcess {
 public:
  ChildProcess(const std::string& program, const std::vector<std::string>& args);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int sig) const;
  // Waits for exit; returns the exit status (128 + signal if killed), or -1 on timeout.
  int wait(int timeout_ms);

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
};

// A path of the build tree (USVT_BINARY_DIR).
std::string binary_path(const std::string& relative);

}  // namespace usvt::test
