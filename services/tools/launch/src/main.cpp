// usvt-launch: starts the stage processes of a pipeline file, shows their health, restarts crashed stages and
// stops them all cleanly on Ctrl-C / SIGTERM.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <thread>

#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/types.hpp"
#include "usvt/launch/pipeline_file.hpp"
#include "usvt/launch/supervisor.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/runtime/health.hpp"

namespace {

using usvt::launch::StageStatus;

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string self_directory() {
  char buffer[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  if (n <= 0) return ".";
  return directory_of(std::string(buffer, static_cast<std::size_t>(n)));
}

struct LatestHealth {
  std::string stage;
  std::string state;
  std::uint64_t processed = 0, dropped = 0, errors = 0;
  double p50_ms = 0, p99_ms = 0;
  // From counters input_latency_p50_us / _p99_us where a stage reports them (the tracker: since the newest
  // input of each output, next to its camera-to-tracks latency).
  double input_p50_ms = -1, input_p99_ms = -1;
  // Lockstep flow control, where a stage reports it (ingest): flow_window_frames < 0 when it does not.
  std::int64_t flow_window_frames = -1;
  std::uint64_t max_frames_in_flight = 0, credit_timeouts = 0, uncredited_frames = 0;
  // Losses the stage saw: per input topic, gaps in the writer's sequence numbers; the tracker's frames never
  // tracked at the end of a sequence and frames refused for going backwards.
  std::map<std::string, std::uint64_t> lost;
  std::uint64_t frames_missing_at_end = 0, frames_backwards = 0;
  std::string status;
  std::int64_t received_ns = 0;  // when the last sample came (monotonic)
};

// A running stage whose health has not come for this long is shown as silent (stopped, hung, or cut off from
// the bus): the stages publish it every second.
constexpr std::int64_t kSilentAfterNs = 3'000'000'000;

// The table's health column: the stage's state, or "silent Ns" when its health stopped coming.
std::string health_text(const LatestHealth& h, bool running, std::int64_t now_ns) {
  if (running && h.received_ns > 0 && now_ns - h.received_ns > kSilentAfterNs)
    return "silent " + std::to_string((now_ns - h.received_ns) / 1'000'000'000) + "s";
  return h.state;
}

std::uint64_t total_lost(const LatestHealth& h) {
  std::uint64_t n = 0;
  for (const auto& [topic, lost] : h.lost)
    n += lost;
  return n;
}

const char* state_name(usvt_msg_StageState s) {
  switch (s) {
    case usvt_msg_STAGE_STARTING:
      return "starting";
    case usvt_msg_STAGE_RUNNING:
      return "running";
    case usvt_msg_STAGE_DEGRADED:
      return "degraded";
    case usvt_msg_STAGE_STOPPING:
      return "stopping";
  }
  return "?";
}

void print_table(const usvt::launch::Supervisor& supervisor, const std::map<pid_t, LatestHealth>& health,
                 std::int64_t now_ns) {
  std::fprintf(stderr, "%-10s %8s %-11s %4s %-9s %10s %8s %8s %7s %8s %8s  %s\n", "stage", "pid", "process",
               "rst", "health", "processed", "dropped", "lost", "errors", "p50 ms", "p99 ms", "status");
  for (const auto& s : supervisor.stages()) {
    const auto it = s.pid > 0 ? health.find(s.pid) : health.end();
    LatestHealth h;
    h.state = "-";
    if (it != health.end()) h = it->second;
    std::fprintf(stderr, "%-10s %8d %-11s %4u %-9s %10llu %8llu %8llu %7llu %8.2f %8.2f  %s\n",
                 s.spec.name.c_str(), static_cast<int>(s.pid), usvt::launch::to_string(s.status), s.restarts,
                 health_text(h, s.status == StageStatus::kRunning, now_ns).c_str(),
                 static_cast<unsigned long long>(h.processed), static_cast<unsigned long long>(h.dropped),
                 static_cast<unsigned long long>(total_lost(h)), static_cast<unsigned long long>(h.errors),
                 h.p50_ms, h.p99_ms,
                 s.status == StageStatus::kRunning ? h.status.c_str() : s.last_exit_text.c_str());
  }
}

void take_health(usvt::dds::Reader<usvt_msg_StageHealth>& reader, std::map<pid_t, LatestHealth>& health) {
  std::vector<usvt::dds::Owned<usvt_msg_StageHealth>> samples;
  while (true) {
    samples.clear();
    auto n = reader.take(samples, 64);
    if (!n || *n == 0) return;
    const std::int64_t now = usvt::runtime::monotonic_ns();
    for (auto& s : samples) {
      auto& h = health[static_cast<pid_t>(s->pid)];
      h.received_ns = now;
      h.stage = s->stage;
      h.state = state_name(s->state);
      h.processed = s->processed;
      h.dropped = s->dropped;
      h.errors = s->errors;
      h.p50_ms = s->latency_p50_ms;
      h.p99_ms = s->latency_p99_ms;
      h.status = s->status;
      for (std::uint32_t i = 0; i < s->counters._length; ++i) {
        const std::string name = s->counters._buffer[i].name;
        const double ms = static_cast<double>(s->counters._buffer[i].value) * 1e-3;
        if (name == "input_latency_p50_us") h.input_p50_ms = ms;
        if (name == "input_latency_p99_us") h.input_p99_ms = ms;
        const std::uint64_t value = s->counters._buffer[i].value;
        if (name == "flow_window_frames") h.flow_window_frames = static_cast<std::int64_t>(value);
        if (name == "max_frames_in_flight") h.max_frames_in_flight = value;
        if (name == "credit_timeouts") h.credit_timeouts = value;
        if (name == "uncredited_frames") h.uncredited_frames = value;
        if (name == "frames_missing_at_end") h.frames_missing_at_end = value;
        if (name == "frames_backwards") h.frames_backwards = value;
      }
      for (std::uint32_t i = 0; i < s->topics._length; ++i)
        h.lost[s->topics._buffer[i].topic] = s->topics._buffer[i].lost;
    }
  }
}

// One stage's totals over its processes (a restart starts a new count): what it processed, dropped and lost.
struct StageTotals {
  std::uint64_t processed = 0, dropped = 0, errors = 0, lost = 0, missing_at_end = 0, backwards = 0;
  std::map<std::string, std::uint64_t> lost_by_topic;
  const LatestHealth* last = nullptr;  // the stage's last process (its latency figures)
};

StageTotals stage_totals(const std::string& stage, const std::map<pid_t, LatestHealth>& health) {
  StageTotals t;
  for (const auto& [pid, h] : health) {
    if (h.stage != stage) continue;
    t.processed += h.processed;
    t.dropped += h.dropped;
    t.errors += h.errors;
    t.missing_at_end += h.frames_missing_at_end;
    t.backwards += h.frames_backwards;
    for (const auto& [topic, lost] : h.lost) {
      t.lost += lost;
      if (lost > 0) t.lost_by_topic[topic] += lost;
    }
    t.last = &h;
  }
  return t;
}

// ", lost 163 (usvt/camera/image 163)", and the tracker's frames missing at the end and refused.
std::string losses_text(const StageTotals& t) {
  std::string text = ", lost " + std::to_string(t.lost);
  std::string topics;
  for (const auto& [topic, lost] : t.lost_by_topic)
    topics += (topics.empty() ? "" : ", ") + topic + " " + std::to_string(lost);
  if (!topics.empty()) text += " (" + topics + ")";
  if (t.missing_at_end > 0) text += ", " + std::to_string(t.missing_at_end) + " frames missing at the end";
  if (t.backwards > 0) text += ", " + std::to_string(t.backwards) + " frames refused (going backwards)";
  return text;
}

void print_summary_line(const usvt::launch::StageRuntime& s, const std::map<pid_t, LatestHealth>& health) {
  const StageTotals t = stage_totals(s.spec.name, health);
  const LatestHealth none;
  const LatestHealth& last = t.last != nullptr ? *t.last : none;
  char input_latency[96] = "";
  if (last.input_p50_ms >= 0 && last.input_p99_ms >= 0)
    std::snprintf(input_latency, sizeof input_latency, ", input latency p50 %.2f ms p99 %.2f ms",
                  last.input_p50_ms, last.input_p99_ms);
  char flow[160] = "";
  if (last.flow_window_frames >= 0)
    std::snprintf(flow, sizeof flow,
                  ", flow window %lld frames: max %llu in flight, %llu credit timeouts, %llu uncredited",
                  static_cast<long long>(last.flow_window_frames),
                  static_cast<unsigned long long>(last.max_frames_in_flight),
                  static_cast<unsigned long long>(last.credit_timeouts),
                  static_cast<unsigned long long>(last.uncredited_frames));
  std::fprintf(
      stderr,
      "  %-10s restarts %u, last %s, processed %llu, dropped %llu%s, errors %llu, latency p50 %.2f ms "
      "p99 %.2f ms%s%s\n",
      s.spec.name.c_str(), s.restarts, s.last_exit_text.c_str(), static_cast<unsigned long long>(t.processed),
      static_cast<unsigned long long>(t.dropped), losses_text(t).c_str(),
      static_cast<unsigned long long>(t.errors), last.p50_ms, last.p99_ms, input_latency, flow);
}

// A lockstep pipeline passes --lockstep to its stages.
bool is_lockstep(const usvt::launch::PipelineSpec& spec) {
  return std::any_of(spec.stages.begin(), spec.stages.end(), [](const usvt::launch::StageSpec& s) {
    return std::find(s.command.begin(), s.command.end(), "--lockstep") != s.command.end();
  });
}

struct FaultPlan {
  std::string stage;
  double at_s = 0;
  bool done = false;
};

void inject_faults(std::vector<FaultPlan>& plan, usvt::launch::Supervisor& supervisor,
                   std::int64_t since_ns) {
  for (auto& f : plan) {
    if (f.done || since_ns < static_cast<std::int64_t>(f.at_s * 1e9)) continue;
    f.done = true;
    const auto* stage = supervisor.find(f.stage);
    usvt::log::get().warn("fault injection: SIGKILL to {} (pid {}) at {:.2f} s", f.stage,
                          stage ? stage->pid : -1, since_ns / 1e9);
    if (auto s = supervisor.signal(f.stage, SIGKILL); !s.is_ok()) usvt::log::get().warn("{}", s.to_string());
  }
}

void log_event(const usvt::launch::SupervisorEvent& e, const usvt::launch::Supervisor& supervisor,
               usvt::dds::Node& node, std::uint64_t& total_restarts) {
  using Kind = usvt::launch::SupervisorEvent::Kind;
  auto& logger = usvt::log::get();
  if (e.kind == Kind::kExited) {
    const auto* stage = supervisor.find(e.stage);
    if (stage != nullptr && stage->last_exit_code == 0) {
      logger.info("{} (pid {}) {}", e.stage, e.pid, e.text);
    } else {
      logger.warn("{} (pid {}) {}", e.stage, e.pid, e.text);
      node.health().add_error();
    }
  } else if (e.kind == Kind::kStarted) {
    logger.warn("{} started again (pid {}, {})", e.stage, e.pid, e.text);
    node.health().set("restarts", ++total_restarts);
  } else {
    logger.warn("{}: {}", e.stage, e.text);
  }
}

// The command line.
struct Options {
  usvt::dds::NodeOptions node = default_node_options();
  std::string pipeline_path, config_dir, log_dir, exit_when;
  std::vector<std::string> vars, bin_dirs, faults;
  double health_period_s = -1;  // [s]; < 0: the pipeline file's
  bool no_table = false;

  static usvt::dds::NodeOptions default_node_options() {
    usvt::dds::NodeOptions o;
    o.health_period_ms = 1000;
    return o;
  }
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("pipeline", o.pipeline_path, "pipeline file (e.g. deploy/pipeline.yaml)")->required();
  app.add_option("--dds-config", o.node.dds_config, "Cyclone XML for every stage (default: {dds_config})");
  app.add_option("--domain", o.node.domain, "DDS domain id for every stage");
  app.add_option("--log-level", o.node.log_level,
                 "log level of the launcher and, via {log_level}, the stages")
      ->capture_default_str();
  app.add_option("--config-dir", o.config_dir,
                 "stage configs (default: the pipeline file's config/ sibling)");
  app.add_option("--var", o.vars, "NAME=VALUE for {NAME} in the pipeline file (repeatable)");
  app.add_option("--bin-dir", o.bin_dirs, "look up stage executables here first (repeatable)");
  app.add_option("--log-dir", o.log_dir, "write each stage's output to DIR/<stage>.log");
  app.add_option("--exit-when", o.exit_when, "stop everything when this stage exits, with its exit code");
  app.add_option("--kill", o.faults, "fault injection: STAGE@SECONDS sends SIGKILL to STAGE at that time");
  app.add_option("--health-period", o.health_period_s, "seconds between health tables (0: none)");
  app.add_flag("--no-table", o.no_table, "no health table on the terminal");
}

// The pipeline file's variables: the launch's own, then --var NAME=VALUE. Logs and returns nullopt on a bad
// --var.
std::optional<usvt::launch::Variables> pipeline_variables(const Options& o, const std::string& deploy_dir) {
  usvt::launch::Variables variables{
      {"config_dir", o.config_dir.empty() ? deploy_dir + "/config" : o.config_dir},
      {"dds_config", o.node.dds_config},
      {"domain", std::to_string(o.node.domain < 0 ? 0 : o.node.domain)},
      {"log_level", o.node.log_level},
      {"deploy_dir", deploy_dir},
      // A real-time replay started with --wall-epoch-ns {replay_epoch_ns} begins 2 s after the launch and a
      // restarted ingest skips what it missed.
      {"replay_epoch_ns", std::to_string(usvt::runtime::wall_time_ns() + 2'000'000'000LL)},
      // This launch, for state that only a restart within it may resume (usvt-track --run-id).
      {"run_id", std::to_string(::getpid()) + "-" + std::to_string(usvt::runtime::wall_time_ns())},
  };
  for (const auto& v : o.vars) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0) {
      usvt::log::get().error("--var '{}': expected NAME=VALUE", v);
      return std::nullopt;
    }
    variables[v.substr(0, eq)] = v.substr(eq + 1);
  }
  return variables;
}

// --kill STAGE@SECONDS. Logs and returns nullopt on a malformed one.
std::optional<std::vector<FaultPlan>> parse_faults(const std::vector<std::string>& faults) {
  std::vector<FaultPlan> plan;
  for (const auto& f : faults) {
    const auto at = f.find('@');
    char* end = nullptr;
    const double t = at == std::string::npos ? -1 : std::strtod(f.c_str() + at + 1, &end);
    if (at == std::string::npos || t < 0 || end == nullptr || *end != '\0') {
      usvt::log::get().error("--kill '{}': expected STAGE@SECONDS", f);
      return std::nullopt;
    }
    plan.push_back({f.substr(0, at), t, false});
  }
  return plan;
}

bool has_stage(const usvt::launch::PipelineSpec& spec, const std::string& name) {
  bool known = false;
  for (const auto& s : spec.stages)
    known = known || s.name == name;
  return known;
}

// The stages named by --kill and --exit-when are in the pipeline. Logs and returns false when one is not.
[[nodiscard]] bool check_stage_names(const Options& o, const usvt::launch::PipelineSpec& spec,
                                     const std::vector<FaultPlan>& plan) {
  for (const auto& f : plan) {
    if (!has_stage(spec, f.stage)) {
      usvt::log::get().error("--kill: no stage '{}' in {}", f.stage, o.pipeline_path);
      return false;
    }
  }
  if (!o.exit_when.empty() && !has_stage(spec, o.exit_when)) {
    usvt::log::get().error("--exit-when: no stage '{}' in {}", o.exit_when, o.pipeline_path);
    return false;
  }
  return true;
}

// The pipeline to run and the faults to inject.
struct Pipeline {
  usvt::launch::PipelineSpec spec;
  std::vector<FaultPlan> faults;
};

// Fills in the DDS configuration's default, then reads the pipeline file with the variables and checks the
// stage names of the command line. Logs and returns nullopt on any problem (exit code 2).
std::optional<Pipeline> load_pipeline(Options& o) {
  // The launcher joins the stages' domain with their configuration (for their health samples).
  const std::string deploy_dir = directory_of(o.pipeline_path);
  if (o.node.dds_config.empty()) o.node.dds_config = deploy_dir + "/cyclonedds/loopback.xml";
  const auto variables = pipeline_variables(o, deploy_dir);
  if (!variables) return std::nullopt;
  auto faults = parse_faults(o.faults);
  if (!faults) return std::nullopt;
  auto spec = usvt::launch::load_pipeline_file(o.pipeline_path, *variables);
  if (!spec) {
    usvt::log::get().error("{}", spec.status().to_string());
    return std::nullopt;
  }
  if (!check_stage_names(o, *spec, *faults)) return std::nullopt;
  if (o.health_period_s >= 0) spec->health_period_s = o.health_period_s;
  if (o.no_table) spec->health_period_s = 0;
  return Pipeline{std::move(*spec), std::move(*faults)};
}

// The health reader: the launcher's own participant on the stages' domain.
struct HealthReader {
  usvt::dds::Topic<usvt_msg_StageHealth> topic;
  usvt::dds::Reader<usvt_msg_StageHealth> reader;
};

std::optional<HealthReader> make_health_reader(const usvt::dds::Node& node) {
  auto topic = usvt::dds::Topic<usvt_msg_StageHealth>::create(node.participant(), usvt::dds::topics::kHealth);
  if (!topic) {
    usvt::log::get().error("{}", topic.status().to_string());
    return std::nullopt;
  }
  auto reader = usvt::dds::Reader<usvt_msg_StageHealth>::create(node.participant(), *topic,
                                                                usvt::dds::QosProfile::kReliable, 64);
  if (!reader) {
    usvt::log::get().error("{}", reader.status().to_string());
    return std::nullopt;
  }
  return HealthReader{std::move(*topic), std::move(*reader)};
}

// Where the stage executables are looked up: --bin-dir, the launcher's directory and, in the build tree
// (<build>/services/tools/launch/usvt-launch next to <build>/services/<stage>/usvt-<stage>), the stages'.
std::vector<std::string> executable_search_path(const std::vector<std::string>& bin_dirs,
                                                const usvt::launch::PipelineSpec& spec) {
  std::vector<std::string> search = bin_dirs;
  const std::string self = self_directory();
  search.push_back(self);
  for (const auto& s : spec.stages) {
    const std::string& exe = s.command.front();
    if (exe.rfind("usvt-", 0) == 0) {
      search.push_back(self + "/../../" + exe.substr(5));
      search.push_back(self + "/../" + exe.substr(5));
    }
  }
  return search;
}

// Supervises the stages until the run ends (a stop, the --exit-when stage's exit, a stage out of restarts):
// faults, supervisor events, health samples and the periodic table.
usvt::launch::RunEnd supervise(usvt::dds::Node& node, usvt::launch::Supervisor& supervisor,
                               Pipeline& pipeline, const std::string& exit_when,
                               usvt::dds::Reader<usvt_msg_StageHealth>& reader,
                               std::map<pid_t, LatestHealth>& health, std::int64_t t0) {
  std::int64_t last_table = t0;
  std::uint64_t total_restarts = 0;
  std::optional<usvt::launch::RunEnd> end;
  while (!end) {
    node.service().heartbeat();
    (void)node.service().wait_for_stop(std::chrono::milliseconds(10));  // notices an exit within 10 ms
    const std::int64_t now = usvt::runtime::monotonic_ns();
    inject_faults(pipeline.faults, supervisor, now - t0);
    for (const auto& e : supervisor.poll(now))
      log_event(e, supervisor, node, total_restarts);
    take_health(reader, health);
    // The --exit-when stage's job is over once it exited for good (not while a restart is pending).
    end = usvt::launch::run_end(supervisor.stages(), exit_when, node.service().stop_requested());
    if (!end && pipeline.spec.health_period_s > 0 &&
        now - last_table > static_cast<std::int64_t>(pipeline.spec.health_period_s * 1e9)) {
      last_table = now;
      print_table(supervisor, health, now);
    }
  }
  return *end;
}

// Stops the stages, takes their last health and prints the summary. Returns the run's exit code.
int stop_and_summarise(usvt::dds::Node& node, usvt::launch::Supervisor& supervisor,
                       const usvt::launch::RunEnd& end, usvt::dds::Reader<usvt_msg_StageHealth>& reader,
                       std::map<pid_t, LatestHealth>& health, std::int64_t t0) {
  auto& logger = usvt::log::get();
  const int exit_code = end.exit_code;
  if (exit_code != 0) {
    logger.error("{}: stopping the pipeline, exit {}", end.reason, exit_code);
  } else {
    logger.info("{}: stopping the pipeline", end.reason);
  }
  node.service().status("stopping the stages");
  for (const auto& e : supervisor.stop())
    logger.info("{} (pid {}) {}", e.stage, e.pid, e.text);
  take_health(reader, health);  // the stages publish a last sample as they stop
  std::fprintf(stderr, "usvt-launch: summary after %.1f s\n", (usvt::runtime::monotonic_ns() - t0) / 1e9);
  for (const auto& s : supervisor.stages())
    print_summary_line(s, health);
  std::fprintf(stderr, "usvt-launch: %s (exit %d)\n", end.reason.c_str(), exit_code);
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-launch")) return 0;
  CLI::App app{"usvt-launch: runs the pipeline's stage processes from a pipeline file"};
  Options options;
  add_options(app, options);
  CLI11_PARSE(app, argc, argv);

  usvt::log::init("usvt-launch", options.node.log_level);
  auto pipeline = load_pipeline(options);
  if (!pipeline) return usvt::runtime::kExitUsage;
  // Created once the pipeline is known (no thread runs before it): its log names the pipeline's mode.
  options.node.lockstep = is_lockstep(pipeline->spec);
  usvt::dds::Node node("launch", options.node);
  if (!node.start().is_ok()) return usvt::runtime::kExitDdsSetup;
  auto health_reader = make_health_reader(node);
  if (!health_reader) return usvt::runtime::kExitDdsSetup;

  usvt::launch::Supervisor supervisor(
      pipeline->spec, {executable_search_path(options.bin_dirs, pipeline->spec), options.log_dir});
  // A second Ctrl-C exits at once: the stages go with the launcher (they run in their own process groups).
  auto forced_exit = node.service().on_forced_exit([&supervisor] { supervisor.kill_all_now(); });
  if (auto s = supervisor.start(); !s.is_ok()) {
    usvt::log::get().error("{}", s.to_string());
    return usvt::runtime::kExitUsage;
  }
  for (const auto& s : supervisor.stages())
    usvt::log::get().info("started {} (pid {}): {}", s.spec.name, s.pid, s.executable);
  node.service().ready("supervising " + std::to_string(supervisor.stages().size()) + " stages");

  std::map<pid_t, LatestHealth> health;
  const std::int64_t t0 = usvt::runtime::monotonic_ns();
  const auto end =
      supervise(node, supervisor, *pipeline, options.exit_when, health_reader->reader, health, t0);
  return stop_and_summarise(node, supervisor, end, health_reader->reader, health, t0);
}
