#include "test_support.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <stdexcept>
#include <thread>

namespace usvt::test {

std::string loopback_config() {
  return std::string(USVT_SOURCE_DIR) + "/deploy/cyclonedds/loopback.xml";
}

std::string binary_path(const std::string& relative) {
  return std::string(USVT_BINARY_DIR) + "/" + relative;
}

RadarScan make_radar_scan(std::uint64_t seed, std::size_t points) {
  std::mt19937_64 rng(seed);
  const auto next = [&rng](float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(static_cast<double>(rng() >> 11) * 0x1.0p-53);
  };
  RadarScan scan;
  scan.sequence = "seq-" + std::to_string(seed);
  scan.frame = static_cast<std::uint32_t>(seed % 1000 + 1);
  scan.stamp_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(seed);
  scan.points.resize(points);
  for (auto& p : scan.points) {
    p.range_m = next(0, 200);
    p.doppler_mps = next(-10, 10);
    p.azimuth_deg = next(-55, 55);
    p.elevation_deg = next(-22, 22);
    p.power_db = next(0, 30);
    p.x_m = next(0, 200);
    p.y_m = next(-100, 100);
    p.z_m = next(-5, 10);
    p.comp_height_m = next(-5, 10);
    p.comp_velocity_mps = next(-10, 10);
    p.u_px = next(0, 1920);
    p.v_px = next(0, 1080);
    p.label = static_cast<std::int16_t>(rng() % 4) - 1;
    p.instance = static_cast<std::int32_t>(rng() % 50) - 1;
    p.flags = static_cast<std::uint16_t>(rng() & 0x7f);
  }
  return scan;
}

ChildProcess::ChildProcess(const std::string& program, const std::vector<std::string>& args) {
  std::vector<std::string> argv_storage;
  argv_storage.push_back(program);
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_storage)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !reaped_) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
}

void ChildProcess::signal(int sig) const {
  if (pid_ > 0 && !reaped_) ::kill(pid_, sig);
}

int ChildProcess::wait(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
      return -1;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return -1;
#ifdef SYS_pidfd_open
    // Wait on the child's exit as an event (pidfd becomes readable when it exits).
    const int fd = static_cast<int>(::syscall(SYS_pidfd_open, pid_, 0));
    if (fd >= 0) {
      pollfd pfd{fd, POLLIN, 0};
      (void)::poll(&pfd, 1, static_cast<int>(left.count()));
      ::close(fd);
      continue;
    }
#endif
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long>(5, left.count())));
  }
}

}  // namespace usvt::test
