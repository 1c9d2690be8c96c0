// FlowWindow: the bookkeeping of ingest's lockstep flow control (usvt/ingest/flow_window.hpp).
#include <catch2/catch.hpp>

#include "usvt/ingest/config.hpp"
#include "usvt/ingest/flow_window.hpp"

using usvt::ingest::FlowConfig;
using usvt::ingest::FlowWindow;

TEST_CASE("flow window: room until the window is full, a credit makes room again", "[flow]") {
  FlowWindow window(3);
  REQUIRE(window.enabled());
  for (std::int64_t stamp = 100; stamp <= 300; stamp += 100) {
    REQUIRE(window.has_room());
    window.published(stamp);
  }
  CHECK_FALSE(window.has_room());
  CHECK(window.in_flight() == 3);
  CHECK(window.credited(100) == 1);
  CHECK(window.has_room());
  CHECK(window.max_in_flight() == 3);
}

TEST_CASE("flow window: a credit settles its frame and every older one", "[flow]") {
  FlowWindow window(8);
  for (std::int64_t stamp = 1; stamp <= 5; ++stamp)
    window.published(stamp);
  // The tracker never published frame 2 (lost upstream); its output for frame 4 settles 1..4.
  CHECK(window.credited(4) == 4);
  CHECK(window.in_flight() == 1);
  CHECK(window.credited(4) == 0);  // a repeated credit settles nothing
  CHECK(window.credits() == 1);
}

TEST_CASE("flow window: a credit between two stamps settles only the older frames", "[flow]") {
  FlowWindow window(8);
  window.published(10);
  window.published(20);
  CHECK(window.credited(15) == 1);
  CHECK(window.in_flight() == 1);
}

TEST_CASE("flow window: a new tracker forgets the frames in flight at the old one", "[flow]") {
  FlowWindow window(2);
  window.published(1);
  window.published(2);
  CHECK(window.forget_in_flight() == 2);
  CHECK(window.has_room());
  CHECK(window.max_in_flight() == 2);
}

TEST_CASE("flow window: window 0 is off and always has room", "[flow]") {
  FlowWindow window(0);
  CHECK_FALSE(window.enabled());
  for (std::int64_t stamp = 0; stamp < 100; ++stamp)
    window.published(stamp);
  CHECK(window.has_room());
}

TEST_CASE("flow config: window above the maximum and a non-positive timeout are refused", "[flow]") {
  FlowConfig config;
  config.window_frames = usvt::ingest::kMaxFlowWindowFrames;
  CHECK(validate(config).is_ok());
  config.window_frames = usvt::ingest::kMaxFlowWindowFrames + 1;
  CHECK(validate(config).code() == usvt::StatusCode::kInvalidArgument);
  config.window_frames = 8;
  config.credit_timeout_s = 0.0;
  CHECK_FALSE(validate(config).is_ok());
}

TEST_CASE("flow config: ingest.replay.flow keys are read and checked", "[flow]") {
  auto parse = [](const std::string& yaml) {
    auto reader = usvt::config::ConfigReader::from_string(yaml, "test.yaml");
    REQUIRE(reader);
    auto config = usvt::ingest::load_ingest_config(*reader);
    return std::make_pair(config, reader->finish());
  };
  const auto [config, status] =
      parse("ingest:\n  mode: replay\n  replay:\n    flow: {window_frames: 4, credit_timeout_s: 2.5}\n");
  REQUIRE(status.is_ok());
  CHECK(config.replay.flow.window_frames == 4);
  CHECK(config.replay.flow.credit_timeout_s == 2.5);
  const auto [bad, bad_status] = parse("ingest:\n  mode: replay\n  replay:\n    flow: {window_frames: 99}\n");
  CHECK_FALSE(bad_status.is_ok());
  CHECK_THAT(bad_status.to_string(), Catch::Contains("ingest.replay.flow.window_frames"));
}
