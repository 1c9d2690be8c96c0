// The systemd watchdog as a stage's runtime implements it, without systemd: a unix datagram socket stands in
// for $NOTIFY_SOCKET and WATCHDOG_USEC is set as systemd sets it for WatchdogSec=. While the main loop calls
// heartbeat(), WATCHDOG=1 comes every WATCHDOG_USEC/2; when the loop stops (stuck, the runtime's thread still
// alive) the pings stop, so systemd's watchdog fires; when it comes back they resume. boot_units.sh checks
// the same under a real systemd with whole stage processes (SIGSTOP stops every thread; this covers a stuck
// loop).

#include <catch2/catch.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "usvt/runtime/service.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

class NotifySocket {
 public:
  NotifySocket() : path_("/tmp/usvt-watchdog-test-" + std::to_string(::getpid())) {
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    REQUIRE(fd_ >= 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path_.c_str());
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  }
  ~NotifySocket() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }

  // Receives for `duration`, calling `tick` about every 20 ms; returns the arrival times of WATCHDOG=1.
  template <typename Tick>
  std::vector<Clock::time_point> watchdog_pings(milliseconds duration, Tick tick) {
    std::vector<Clock::time_point> pings;
    const auto end = Clock::now() + duration;
    while (Clock::now() < end) {
      tick();
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) > 0) {
        char buffer[256];
        const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
        if (n > 0 && std::string(buffer, static_cast<std::size_t>(n)) == "WATCHDOG=1")
          pings.push_back(Clock::now());
      }
    }
    return pings;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

long long ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration_cast<milliseconds>(b - a).count();
}

}  // namespace

TEST_CASE("WATCHDOG=1 every WATCHDOG_USEC/2 while the main loop beats, none while stuck",
          "[systemd][watchdog]") {
  NotifySocket socket;
  ::setenv("NOTIFY_SOCKET", socket.path().c_str(), 1);
  ::setenv("WATCHDOG_USEC", "400000", 1);  // WatchdogSec=0.4: a ping every 200 ms
  ::unsetenv("WATCHDOG_PID");
  usvt::runtime::Service service("watchdog-test");
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  REQUIRE(service.notifier().watchdog_interval());
  service.ready("testing");

  // The loop beats every 20 ms: about five pings a second, none more than a watchdog interval apart.
  const auto beating = socket.watchdog_pings(milliseconds(1500), [&] { service.heartbeat(); });
  INFO("pings while beating: " << beating.size());
  CHECK(beating.size() >= 4);
  CHECK(beating.size() <= 9);
  for (std::size_t i = 1; i < beating.size(); ++i)
    CHECK(ms_between(beating[i - 1], beating[i]) < 400);

  // The loop is stuck: the runtime's thread keeps running but stops pinging once the last beat is older than
  // the interval (2 x 200 ms), so systemd's watchdog would fire 400 ms after the last ping.
  const auto stuck_from = Clock::now();
  const auto stuck = socket.watchdog_pings(milliseconds(2000), [] {});
  for (const auto& t : stuck) {
    INFO("a ping " << ms_between(stuck_from, t) << " ms after the last beat");
    CHECK(ms_between(stuck_from, t) < 600);
  }
  CHECK(stuck.size() <= 3);

  // The loop is back: pings resume at once.
  const auto back_from = Clock::now();
  const auto back = socket.watchdog_pings(milliseconds(1000), [&] { service.heartbeat(); });
  REQUIRE_FALSE(back.empty());
  CHECK(ms_between(back_from, back.front()) < 400);
  CHECK(back.size() >= 3);
}
