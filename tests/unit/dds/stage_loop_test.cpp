// usvt::dds::StageLoop and write_output over real Cyclone DDS (loopback configuration, domains 83 and 84).
// Every case builds its Node first, before any thread exists, as a stage's main() does.
#include <catch2/catch.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <string>
#include <thread>

#include "test_support.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/stage_loop.hpp"
#include "usvt/dds/types.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace dds = usvt::dds;

namespace {

using Marker = usvt_msg_EndOfSequence;

constexpr int kLiveDomain = 83;
constexpr int kLockstepDomain = 84;
// Long enough that a pass that ran came from a wake-up, not from the wait's timeout.
constexpr std::chrono::milliseconds kLongWait{60'000};

dds::NodeOptions node_options(int domain, bool lockstep) {
  dds::NodeOptions options;
  options.dds_config = usvt::test::loopback_config();
  options.domain = domain;
  options.lockstep = lockstep;
  options.log_level = "warn";
  return options;
}

Marker marker(std::uint32_t frame) {
  Marker m{};
  dds::copy_string(m.sequence_name, "stage_loop");
  m.last_frame = frame;
  return m;
}

// A writer of `topic` on the node's participant, matched with the node's reader of it.
dds::Output<Marker> matched_writer(dds::Node& node, const std::string& topic, dds::QosProfile qos) {
  auto output = dds::make_output<Marker>(node.participant(), topic.c_str(), qos);
  REQUIRE(output);
  REQUIRE(output->writer.wait_for_readers(1, std::chrono::seconds(10)).is_ok());
  return std::move(*output);
}

bool contains(const dds::StageLoop::Triggered& triggered, dds_attach_t id) {
  return std::find(triggered.begin(), triggered.end(), id) != triggered.end();
}

}  // namespace

TEST_CASE("a pass is told which reader woke the loop and a finished pass ends it", "[dds][stage_loop]") {
  dds::Node node("stage_loop_test", node_options(kLiveDomain, false));
  REQUIRE(node.start().is_ok());
  const auto& p = node.participant();
  auto first = dds::make_input<Marker>(p, "test/stage_loop/woke/first", dds::QosProfile::kReliable);
  auto second = dds::make_input<Marker>(p, "test/stage_loop/woke/second", dds::QosProfile::kReliable);
  auto loop = dds::StageLoop::create(node);
  REQUIRE(first);
  REQUIRE(second);
  REQUIRE(loop);
  REQUIRE(loop->attach(first->reader.handle()).is_ok());
  REQUIRE(loop->attach(second->reader.handle()).is_ok());
  auto writer = matched_writer(node, "test/stage_loop/woke/second", dds::QosProfile::kReliable);
  REQUIRE(writer.writer.write(marker(7)).is_ok());

  dds::StageLoop::Triggered woke_by;
  std::uint32_t taken_frame = 0;
  dds::StageLoop::Options options;
  options.ready_status = "testing";
  options.wait_timeout = kLongWait;
  const auto end = loop->run(options, [&](const dds::StageLoop::Triggered& triggered) {
    woke_by = triggered;
    for (auto& s : dds::take_all(*second, node.health()))
      taken_frame = s->last_frame;
    return taken_frame != 0 ? dds::Pass::kFinished : dds::Pass::kContinue;
  });

  CHECK(end == dds::LoopEnd::kFinished);
  CHECK(dds::exit_code(end) == usvt::runtime::kExitOk);
  CHECK(taken_frame == 7);
  CHECK(contains(woke_by, 2));  // the second reader attached
  CHECK_FALSE(contains(woke_by, 1));
  const auto health = node.health().snapshot();
  CHECK(health.state == usvt::runtime::StageState::kRunning);
  CHECK(health.status == "testing");
}

TEST_CASE("a stop request ends a waiting loop as stopped", "[dds][stage_loop]") {
  dds::Node node("stage_loop_test", node_options(kLiveDomain, false));
  REQUIRE(node.start().is_ok());
  auto input =
      dds::make_input<Marker>(node.participant(), "test/stage_loop/stop/in", dds::QosProfile::kReliable);
  auto loop = dds::StageLoop::create(node);
  REQUIRE(input);
  REQUIRE(loop);
  REQUIRE(loop->attach(input->reader.handle()).is_ok());
  auto writer = matched_writer(node, "test/stage_loop/stop/in", dds::QosProfile::kReliable);
  REQUIRE(writer.writer.write(marker(1)).is_ok());

  // The first pass (the sample) lets the stopper go; the stop then comes while the loop waits or just
  // before it does. Either way the loop ends long before the wait's timeout.
  std::promise<void> first_pass;
  std::thread stopper([&node, seen = first_pass.get_future()]() mutable {
    seen.wait();
    node.service().request_stop();
  });
  int passes = 0;
  dds::StageLoop::Options options;
  options.wait_timeout = kLongWait;
  const auto started = std::chrono::steady_clock::now();
  const auto end = loop->run(options, [&](const dds::StageLoop::Triggered&) {
    (void)dds::take_all(*input, node.health());
    if (++passes == 1) first_pass.set_value();
    return dds::Pass::kContinue;
  });
  const auto took = std::chrono::steady_clock::now() - started;
  stopper.join();

  CHECK(end == dds::LoopEnd::kStopped);
  CHECK(dds::exit_code(end) == usvt::runtime::kExitOk);
  CHECK(passes >= 1);
  CHECK(took < kLongWait / 2);
}

TEST_CASE("SIGHUP runs the reload callback and wakes the loop", "[dds][stage_loop]") {
  dds::Node node("stage_loop_test", node_options(kLiveDomain, false));
  REQUIRE(node.start().is_ok());
  auto loop = dds::StageLoop::create(node);
  REQUIRE(loop);
  std::atomic<bool> reloaded{false};
  auto registration = loop->on_reload([&] { reloaded = true; });
  // Handled by the runtime's thread (every thread blocks SIGHUP): the callback runs, then the wake is
  // latched in the waitset's guard until the loop's wait takes it.
  REQUIRE(::kill(::getpid(), SIGHUP) == 0);

  dds::StageLoop::Options options;
  options.wait_timeout = kLongWait;
  bool woke_by_guard = false;
  const auto end = loop->run(options, [&](const dds::StageLoop::Triggered& triggered) {
    woke_by_guard = contains(triggered, dds::WaitSet::kWakeId);
    return reloaded ? dds::Pass::kFinished : dds::Pass::kContinue;
  });

  CHECK(end == dds::LoopEnd::kFinished);
  CHECK(reloaded);
  CHECK(woke_by_guard);
}

TEST_CASE("lockstep: the first pass runs once the output's reader is matched", "[dds][stage_loop]") {
  dds::Node node("stage_loop_test", node_options(kLockstepDomain, true));
  REQUIRE(node.start().is_ok());
  const auto& p = node.participant();
  const auto qos = node.data_qos(dds::QosProfile::kReliable);
  auto input = dds::make_input<Marker>(p, "test/stage_loop/downstream/in", qos);
  auto output = dds::make_output<Marker>(p, "test/stage_loop/downstream/out", qos);
  auto loop = dds::StageLoop::create(node);
  REQUIRE(input);
  REQUIRE(output);
  REQUIRE(loop);
  REQUIRE(loop->attach(input->reader.handle()).is_ok());

  std::uint32_t matched_at_first_pass = 0;
  int passes = 0;
  dds::LoopEnd end = dds::LoopEnd::kWaitFailed;
  std::thread stage([&] {
    dds::StageLoop::Options options;
    options.downstream_writer = output->writer.handle();
    options.wait_timeout = std::chrono::milliseconds(10);  // passes come fast once the loop runs
    end = loop->run(options, [&](const dds::StageLoop::Triggered&) {
      if (++passes == 1) {
        const auto matched = output->writer.matched_readers();
        matched_at_first_pass = matched ? *matched : 0;
      }
      return dds::take_all(*input, node.health()).empty() ? dds::Pass::kContinue : dds::Pass::kFinished;
    });
  });
  // The consumer appears only now, while the loop waits for it.
  auto consumer = dds::make_input<Marker>(p, "test/stage_loop/downstream/out", dds::QosProfile::kLockstep);
  REQUIRE(consumer);
  auto writer = matched_writer(node, "test/stage_loop/downstream/in", qos);
  REQUIRE(writer.writer.write(marker(1)).is_ok());
  stage.join();

  CHECK(end == dds::LoopEnd::kFinished);
  CHECK(passes >= 1);
  CHECK(matched_at_first_pass == 1);
}

TEST_CASE("lockstep: a stop before the output's reader is matched ends the run without a pass",
          "[dds][stage_loop]") {
  dds::Node node("stage_loop_test", node_options(kLockstepDomain, true));
  REQUIRE(node.start().is_ok());
  auto output = dds::make_output<Marker>(node.participant(), "test/stage_loop/no_downstream/out",
                                         dds::QosProfile::kLockstep);
  auto loop = dds::StageLoop::create(node);
  REQUIRE(output);
  REQUIRE(loop);
  node.service().request_stop();

  int passes = 0;
  dds::StageLoop::Options options;
  options.downstream_writer = output->writer.handle();
  const auto end = loop->run(options, [&](const dds::StageLoop::Triggered&) {
    ++passes;
    return dds::Pass::kContinue;
  });

  CHECK(end == dds::LoopEnd::kNotStarted);
  CHECK(dds::exit_code(end) == usvt::runtime::kExitOk);
  CHECK(passes == 0);
  CHECK(node.health().snapshot().state != usvt::runtime::StageState::kRunning);  // never ready
}

TEST_CASE("the exit code of a failed wait is the DDS failure code", "[dds][stage_loop]") {
  CHECK(dds::exit_code(dds::LoopEnd::kWaitFailed) == usvt::runtime::kExitDdsFailure);
  CHECK(dds::exit_code(dds::LoopEnd::kStopped) == usvt::runtime::kExitOk);
  CHECK(dds::exit_code(dds::LoopEnd::kFinished) == usvt::runtime::kExitOk);
  CHECK(dds::exit_code(dds::LoopEnd::kNotStarted) == usvt::runtime::kExitOk);
}

TEST_CASE("write_output: a written sample is not counted, a failed write is counted as dropped",
          "[dds][stage_loop]") {
  dds::Node node("stage_loop_test", node_options(kLiveDomain, false));
  REQUIRE(node.start().is_ok());
  auto input =
      dds::make_input<Marker>(node.participant(), "test/stage_loop/write/out", dds::QosProfile::kReliable);
  REQUIRE(input);
  auto output = matched_writer(node, "test/stage_loop/write/out", dds::QosProfile::kReliable);

  CHECK(dds::write_output(node, output.writer, marker(3)) == dds::WriteResult::kWritten);
  CHECK(node.health().snapshot().dropped == 0);

  SECTION("a deleted writer") {
    REQUIRE(dds_delete(output.writer.handle()) == DDS_RETCODE_OK);
    CHECK(dds::write_output(node, output.writer, marker(4)) == dds::WriteResult::kDropped);
    CHECK(node.health().snapshot().dropped == 1);
  }
}

TEST_CASE("write_output: a stop cancels a lockstep write blocked on a full reader", "[dds][stage_loop]") {
  dds::Node node("stage_loop_test", node_options(kLockstepDomain, true));
  REQUIRE(node.start().is_ok());
  constexpr int kQueue = dds::kLockstepMinSamples;
  auto input = dds::make_input<Marker>(node.participant(), "test/stage_loop/cancel/out",
                                       dds::QosProfile::kLockstep, kQueue);
  REQUIRE(input);
  auto output = matched_writer(node, "test/stage_loop/cancel/out", dds::QosProfile::kLockstep);
  for (std::uint32_t i = 1; i <= static_cast<std::uint32_t>(kQueue); ++i)
    REQUIRE(dds::write_output(node, output.writer, marker(i)) == dds::WriteResult::kWritten);

  // The reader is full and never taken from: the next write blocks until the stop cancels it.
  std::thread stopper([&node] { node.service().request_stop(); });
  const auto result = dds::write_output(node, output.writer, marker(kQueue + 1));
  stopper.join();

  CHECK(result == dds::WriteResult::kCancelled);
  CHECK(node.health().snapshot().dropped == 0);
}
