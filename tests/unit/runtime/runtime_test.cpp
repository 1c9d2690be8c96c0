#include <catch2/catch.hpp>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>

#include "usvt/runtime/health.hpp"
#include "usvt/runtime/notify.hpp"

using usvt::runtime::Health;
using usvt::runtime::Notifier;

TEST_CASE("health counts seq gaps as lost and restarts as a reset", "[runtime][health]") {
  Health health("test");
  for (std::uint64_t seq : {1, 2, 3, 7, 8, 1, 2})
    health.record_received("usvt/radar/scan", seq);
  const auto snap = health.snapshot();
  REQUIRE(snap.topics.size() == 1);
  CHECK(snap.topics[0].second.received == 7);
  CHECK(snap.topics[0].second.lost == 3);
}

TEST_CASE("health latency percentiles come from recorded samples", "[runtime][health]") {
  Health health("test");
  for (int i = 1; i <= 100; ++i)
    health.record_latency_ns(i * 1'000'000LL);
  const auto snap = health.snapshot();
  CHECK(snap.latency_p50_ms == Approx(51.0).margin(1.0));
  CHECK(snap.latency_p99_ms == Approx(99.0).margin(1.0));
  CHECK(snap.latency_max_ms == Approx(100.0));
}

TEST_CASE("named counters add and set", "[runtime][health]") {
  Health health("test");
  health.add("decode_failures");
  health.add("decode_failures", 2);
  health.set("queue_depth", 5);
  CHECK(health.counter("decode_failures") == 3);
  CHECK(health.counter("queue_depth") == 5);
  CHECK(health.counter("missing") == 0);
}

TEST_CASE("notifier is a no-op without NOTIFY_SOCKET", "[runtime][notify]") {
  ::unsetenv("NOTIFY_SOCKET");
  Notifier notifier;
  CHECK_FALSE(notifier.enabled());
  CHECK(notifier.ready().is_ok());
}

TEST_CASE("notifier sends datagrams to NOTIFY_SOCKET and reads WATCHDOG_USEC", "[runtime][notify]") {
  const std::string path = "/tmp/usvt-notify-unit-" + std::to_string(::getpid());
  ::unlink(path.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path.c_str());
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  ::unsetenv("WATCHDOG_PID");
  Notifier notifier;
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  REQUIRE(notifier.enabled());
  REQUIRE(notifier.watchdog_interval());
  CHECK(notifier.watchdog_interval()->count() == 3000000);
  REQUIRE(notifier.ready().is_ok());
  char buffer[64] = {};
  const ssize_t n = ::recv(fd, buffer, sizeof(buffer) - 1, 0);  // blocking: the datagram is already queued
  CHECK(std::string(buffer, static_cast<std::size_t>(n)) == "READY=1");
  ::close(fd);
  ::unlink(path.c_str());
}
