// usvt::launch: pipeline files (placeholders, defaults, errors with file:line) and the process supervisor
// (restart policy, budget, stop order, SIGKILL escalation) on small shell children.
#include <catch2/catch.hpp>
#include <csignal>
#include <ctime>

#include "usvt/launch/pipeline_file.hpp"
#include "usvt/launch/supervisor.hpp"

using namespace usvt::launch;

namespace {

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

// Polls the supervisor until `done` holds or 10 s pass; returns every event seen.
template <typename Done>
std::vector<SupervisorEvent> poll_until(Supervisor& supervisor, Done done) {
  std::vector<SupervisorEvent> all;
  const std::int64_t deadline = now_ns() + 10'000'000'000LL;
  while (!done() && now_ns() < deadline) {
    for (auto& e : supervisor.poll(now_ns()))
      all.push_back(e);
    const timespec pause{0, 5'000'000};
    nanosleep(&pause, nullptr);
  }
  return all;
}

PipelineSpec shell_pipeline(const std::vector<std::pair<std::string, std::string>>& scripts,
                            RestartPolicy policy, unsigned max_restarts) {
  PipelineSpec spec;
  spec.source = "test";
  spec.restart_backoff_s = 0.01;
  spec.restart_backoff_max_s = 0.02;
  spec.max_restarts = max_restarts;
  spec.stop_timeout_s = 0.5;
  for (const auto& [name, script] : scripts)
    spec.stages.push_back({name, {"/bin/sh", "-c", script}, policy, false});
  return spec;
}

}  // namespace

TEST_CASE("pipeline file: placeholders, defaults and common args", "[launch]") {
  const std::string yaml = R"(launch:
  order: [a, b]
  defaults: [rate=1, tracker=bytetrack]
  common_args: [--domain, "{domain}"]
  stages:
    a: {command: [usvt-a, --rate, "{rate}"]}
    b: {command: [usvt-b, "--tracker={tracker}"], restart: never, common_args: false}
)";
  auto spec = parse_pipeline(yaml, "p.yaml", {{"domain", "7"}, {"rate", "2"}});
  REQUIRE(spec);
  REQUIRE(spec->stages.size() == 2);
  CHECK(spec->stages[0].command == std::vector<std::string>{"usvt-a", "--rate", "2", "--domain", "7"});
  CHECK(spec->stages[1].command == std::vector<std::string>{"usvt-b", "--tracker=bytetrack"});
  CHECK(spec->stages[1].restart == RestartPolicy::kNever);
  CHECK(spec->stages[0].restart == RestartPolicy::kOnFailure);
}

TEST_CASE("pipeline file: every problem is named with its key", "[launch]") {
  const std::string yaml = R"(launch:
  order: [a, missing]
  stages:
    a: {command: [usvt-a, "{nope}"], restart: sometimes}
  surprise: 1
)";
  auto spec = parse_pipeline(yaml, "p.yaml", {});
  REQUIRE_FALSE(spec);
  const std::string m = spec.status().message();
  CHECK_THAT(m, Catch::Contains("unknown variable {nope}"));
  CHECK_THAT(m, Catch::Contains("launch.stages.a.command[1]"));
  CHECK_THAT(m, Catch::Contains("'sometimes' is not one of never, on-failure, always"));
  CHECK_THAT(m, Catch::Contains("launch.stages.missing does not exist"));
  CHECK_THAT(m, Catch::Contains("p.yaml:5") && Catch::Contains("launch.surprise"));
}

TEST_CASE("pipeline file: unclosed placeholder and missing file", "[launch]") {
  CHECK_FALSE(expand("{open", {}, "x"));
  CHECK(*expand("a{b}c", {{"b", "B"}}, "x") == "aBc");
  auto missing = load_pipeline_file("/nonexistent/pipeline.yaml", {});
  REQUIRE_FALSE(missing);
  CHECK_THAT(missing.status().message(), Catch::Contains("/nonexistent/pipeline.yaml"));
}

TEST_CASE("supervisor: a failing stage is restarted until its budget is used up", "[launch]") {
  Supervisor supervisor(shell_pipeline({{"crashy", "exit 3"}}, RestartPolicy::kOnFailure, 2), {});
  REQUIRE(supervisor.start().is_ok());
  auto events = poll_until(supervisor, [&] { return supervisor.all_done(); });
  const auto* stage = supervisor.find("crashy");
  REQUIRE(stage != nullptr);
  CHECK(stage->status == StageStatus::kGaveUp);
  CHECK(stage->restarts == 2);
  CHECK(stage->last_exit_text == "exit 3");
  CHECK(supervisor.failed());
  CHECK(std::count_if(events.begin(), events.end(),
                      [](const auto& e) { return e.kind == SupervisorEvent::Kind::kGaveUp; }) == 1);
}

TEST_CASE("supervisor: a clean exit is not restarted under on-failure", "[launch]") {
  Supervisor supervisor(shell_pipeline({{"done", "exit 0"}}, RestartPolicy::kOnFailure, 3), {});
  REQUIRE(supervisor.start().is_ok());
  poll_until(supervisor, [&] { return supervisor.all_done(); });
  CHECK(supervisor.find("done")->restarts == 0);
  CHECK(supervisor.find("done")->status == StageStatus::kExited);
  CHECK_FALSE(supervisor.failed());
}

TEST_CASE("supervisor: a killed stage comes back with a new pid", "[launch]") {
  Supervisor supervisor(shell_pipeline({{"worker", "exec sleep 30"}}, RestartPolicy::kOnFailure, 3), {});
  REQUIRE(supervisor.start().is_ok());
  const pid_t first = supervisor.find("worker")->pid;
  REQUIRE(supervisor.signal("worker", SIGKILL).is_ok());
  poll_until(supervisor, [&] {
    return supervisor.find("worker")->restarts == 1 &&
           supervisor.find("worker")->status == StageStatus::kRunning;
  });
  const auto* stage = supervisor.find("worker");
  CHECK(stage->restarts == 1);
  CHECK(stage->pid != first);
  CHECK(stage->status == StageStatus::kRunning);
  supervisor.stop();
  CHECK(stage->status == StageStatus::kExited);
  CHECK(stage->last_exit_text == "killed by SIGTERM");
}

TEST_CASE("supervisor: a stage that ignores SIGTERM is killed after the stop timeout, in reverse order",
          "[launch]") {
  Supervisor supervisor(
      shell_pipeline({{"first", "exec sleep 30"}, {"stubborn", "trap '' TERM; while :; do sleep 0.05; done"}},
                     RestartPolicy::kOnFailure, 0),
      {});
  REQUIRE(supervisor.start().is_ok());
  // Let the shell install its trap: wait until it has run for a moment (it is polled, not slept on).
  const std::int64_t t0 = now_ns();
  poll_until(supervisor, [&] { return now_ns() - t0 > 200'000'000; });
  const auto events = supervisor.stop();
  REQUIRE(events.size() >= 3);
  CHECK(events[0].stage == "stubborn");
  CHECK_THAT(events[0].text, Catch::Contains("SIGKILL"));
  CHECK(supervisor.find("stubborn")->last_exit_text == "killed by SIGKILL");
  CHECK(supervisor.find("first")->last_exit_text == "killed by SIGTERM");
}

TEST_CASE("supervisor: a missing executable is reported before anything starts", "[launch]") {
  PipelineSpec spec = shell_pipeline({{"ok", "exec sleep 30"}}, RestartPolicy::kNever, 0);
  spec.stages.push_back({"ghost", {"usvt-no-such-stage"}, RestartPolicy::kNever, false});
  Supervisor supervisor(spec, {{"/nonexistent"}, ""});
  const auto s = supervisor.start();
  REQUIRE_FALSE(s.is_ok());
  CHECK_THAT(s.message(), Catch::Contains("ghost") && Catch::Contains("usvt-no-such-stage"));
  CHECK(supervisor.find("ok")->pid == -1);
}

namespace {

StageRuntime stage_in(const std::string& name, StageStatus status, int code, RestartPolicy policy,
                      bool optional = false) {
  StageRuntime s;
  s.spec = {name, {"/bin/true"}, policy, optional};
  s.status = status;
  s.last_exit_code = code;
  s.last_exit_text = code == 0 ? "exit 0" : "exit " + std::to_string(code);
  if (status == StageStatus::kGaveUp) s.gave_up_text = "restart budget of 0 used up";
  return s;
}

}  // namespace

TEST_CASE("run end: a stage failed for good stops the run, naming it", "[launch]") {
  const auto running = stage_in("track", StageStatus::kRunning, 0, RestartPolicy::kOnFailure);
  SECTION("restart budget used up") {
    const auto gave_up = stage_in("sync", StageStatus::kGaveUp, 137, RestartPolicy::kOnFailure);
    const auto end = run_end({gave_up, running}, "track", false);
    REQUIRE(end);
    CHECK(end->exit_code == kExitStageFailed);
    CHECK_THAT(end->reason, Catch::Contains("'sync'") && Catch::Contains("restart budget of 0 used up"));
  }
  SECTION("failed under restart: never") {
    const auto never = stage_in("ingest", StageStatus::kExited, 3, RestartPolicy::kNever);
    const auto end = run_end({running, never}, "track", false);
    REQUIRE(end);
    CHECK(end->exit_code == kExitStageFailed);
    CHECK_THAT(end->reason, Catch::Contains("'ingest'") && Catch::Contains("restart: never"));
  }
  SECTION("the --exit-when stage failing for good exits with its own status") {
    const auto track = stage_in("track", StageStatus::kGaveUp, 137, RestartPolicy::kOnFailure);
    CHECK(run_end({track}, "track", false)->exit_code == 137);
  }
  SECTION("an optional stage's failure does not") {
    const auto opt = stage_in("viz", StageStatus::kGaveUp, 1, RestartPolicy::kOnFailure, true);
    CHECK_FALSE(run_end({opt, running}, "track", false));
  }
  SECTION("a failure wins over a stop request") {
    const auto gave_up = stage_in("cluster", StageStatus::kGaveUp, 137, RestartPolicy::kOnFailure);
    CHECK(run_end({gave_up, running}, "track", true)->exit_code == kExitStageFailed);
  }
}

TEST_CASE("run end: stop requests, the --exit-when stage and completion", "[launch]") {
  const auto running = stage_in("track", StageStatus::kRunning, 0, RestartPolicy::kOnFailure);
  const auto backing_off = stage_in("track", StageStatus::kBackingOff, 137, RestartPolicy::kOnFailure);
  const auto finished = stage_in("track", StageStatus::kExited, 0, RestartPolicy::kOnFailure);
  const auto ingest_done = stage_in("ingest", StageStatus::kExited, 0, RestartPolicy::kNever);
  CHECK_FALSE(run_end({running, ingest_done}, "track", false));
  CHECK_FALSE(run_end({backing_off}, "track", false));  // a restart is pending
  CHECK(run_end({running}, "track", true)->exit_code == kExitInterrupted);
  CHECK(run_end({backing_off}, "track", true)->exit_code == kExitInterrupted);
  CHECK_THAT(run_end({running}, "track", true)->reason, Catch::Contains("before stage 'track' finished"));
  CHECK(run_end({running}, "", true)->exit_code == 0);        // a live run ends with Ctrl-C
  CHECK(run_end({finished}, "track", true)->exit_code == 0);  // finished first: the stop changes nothing
  CHECK(run_end({finished, ingest_done}, "track", false)->exit_code == 0);
  CHECK_FALSE(run_end({running, ingest_done}, "", false));
  CHECK(run_end({finished, ingest_done}, "", false)->exit_code == 0);
}
