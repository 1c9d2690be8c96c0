#include <catch2/catch.hpp>

#include "usvt/ingest/replay_clock.hpp"

using usvt::ingest::PacingMode;
using usvt::ingest::ReplayClock;
using usvt::ingest::ReplayClockConfig;

namespace {
constexpr std::int64_t kMs = 1'000'000;
}

TEST_CASE("real-time pacing spaces samples by their stamps divided by the rate", "[ingest][clock]") {
  ReplayClockConfig config;
  config.rate = 2.0;
  ReplayClock clock(config);
  const std::int64_t t0 = 5'000 * kMs;  // sensor time
  const std::int64_t w0 = 100 * kMs;    // pacing clock
  CHECK(*clock.wait_ns(t0, w0) == 0);   // first sample anchors the clock
  CHECK(*clock.wait_ns(t0 + 100 * kMs, w0) == 50 * kMs);
  CHECK(*clock.wait_ns(t0 + 100 * kMs, w0 + 30 * kMs) == 20 * kMs);
  CHECK(*clock.wait_ns(t0 + 100 * kMs, w0 + 80 * kMs) == 0);  // late: due now
}

TEST_CASE("pause freezes the replay and resume shifts it by the paused time", "[ingest][clock]") {
  ReplayClock clock;
  const std::int64_t t0 = 0;
  CHECK(*clock.wait_ns(t0, 0) == 0);
  clock.toggle_pause(10 * kMs);
  CHECK(clock.paused());
  CHECK_FALSE(clock.wait_ns(t0 + 100 * kMs, 500 * kMs));
  clock.toggle_pause(1'000 * kMs);  // paused for 990 ms
  CHECK_FALSE(clock.paused());
  CHECK(*clock.wait_ns(t0 + 100 * kMs, 1'000 * kMs) == 90 * kMs);

  SECTION("toggles requested from a signal handler apply at the next call") {
    clock.request_toggle_pause();
    CHECK_FALSE(clock.paused());
    CHECK_FALSE(clock.wait_ns(t0 + 200 * kMs, 1'050 * kMs));
    CHECK(clock.paused());
    clock.request_toggle_pause();
    clock.request_toggle_pause();
    clock.request_toggle_pause();  // three toggles: resumed
    CHECK(*clock.wait_ns(t0 + 200 * kMs, 1'100 * kMs) == 140 * kMs);
  }
}

TEST_CASE("lockstep makes every sample due at once", "[ingest][clock]") {
  ReplayClockConfig config;
  config.mode = PacingMode::kLockstep;
  ReplayClock clock(config);
  CHECK(*clock.wait_ns(0, 0) == 0);
  CHECK(*clock.wait_ns(3'600'000 * kMs, 1) == 0);
}

TEST_CASE("rates that are not positive are rejected", "[ingest][clock]") {
  ReplayClockConfig config;
  config.rate = 0.0;
  CHECK_FALSE(usvt::ingest::validate(config).is_ok());
  config.rate = -1.0;
  CHECK_FALSE(usvt::ingest::validate(config).is_ok());
  config.rate = 0.5;
  CHECK(usvt::ingest::validate(config).is_ok());
}

TEST_CASE("the pacer returns when the sample is due and stops on request", "[ingest][clock]") {
  ReplayClock clock;
  usvt::ingest::Pacer pacer(clock, 1 * kMs);
  std::atomic<bool> stop{false};
  CHECK(pacer.wait_until_due(0, stop));
  CHECK(pacer.wait_until_due(2 * kMs, stop));  // waits ~2 ms
  stop = true;
  CHECK_FALSE(pacer.wait_until_due(3'600'000 * kMs, stop));
}

TEST_CASE("progress reports rate and ETA over the measuring window", "[ingest][clock]") {
  usvt::ingest::ProgressMeter meter(600, 2'000 * kMs);
  meter.update(0, 0, false, 0);
  const auto p = meter.update(60, 2'000 * kMs, false, 2'000 * kMs);
  CHECK(p.rate_fps == Approx(30.0));
  CHECK(p.eta_s == Approx(18.0));
  CHECK(p.sensor_time_s == Approx(2.0));
  CHECK(usvt::ingest::format_progress(p) == "frames 60/600 (10.0 %)  30.0 frames/s  ETA 18 s  t=2.0 s");
  const auto paused = meter.update(60, 2'000 * kMs, true, 3'000 * kMs);
  CHECK(paused.eta_s < 0.0);
  CHECK(usvt::ingest::format_progress(paused).find("[paused]") != std::string::npos);
}

TEST_CASE("steps let one sample through while paused and resume continues from there", "[ingest][clock]") {
  ReplayClock clock;
  CHECK(*clock.wait_ns(0, 0) == 0);
  clock.pause(10 * kMs);
  clock.request_step();
  CHECK(*clock.wait_ns(100 * kMs, 20 * kMs) == 0);  // stepped although its time has not come
  CHECK_FALSE(clock.wait_ns(200 * kMs, 30 * kMs));  // one step, one sample
  clock.resume(5'000 * kMs);
  CHECK(*clock.wait_ns(200 * kMs, 5'000 * kMs) == 100 * kMs);  // re-anchored at the stepped sample

  SECTION("a step while running is ignored") {
    clock.request_step();
    clock.pause(6'000 * kMs);
    CHECK_FALSE(clock.wait_ns(300 * kMs, 6'000 * kMs));
  }
}
