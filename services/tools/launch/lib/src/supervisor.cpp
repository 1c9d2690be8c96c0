#include "usvt/launch/supervisor.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>

extern char** environ;

namespace usvt::launch {

namespace {

std::int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

bool is_executable_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

std::string signal_name(int sig) {
  switch (sig) {
    case SIGKILL:
      return "SIGKILL";
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGSEGV:
      return "SIGSEGV";
    case SIGABRT:
      return "SIGABRT";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGHUP:
      return "SIGHUP";
    case SIGPIPE:
      return "SIGPIPE";
    default:
      return "signal " + std::to_string(sig);
  }
}

std::string describe_wait_status(int wait_status, int& code) {
  if (WIFEXITED(wait_status)) {
    code = WEXITSTATUS(wait_status);
    return "exit " + std::to_string(code);
  }
  if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    code = 128 + sig;
    return std::string("killed by ") + signal_name(sig);
  }
  code = 255;
  return "stopped";
}

}  // namespace

const char* to_string(StageStatus status) {
  switch (status) {
    case StageStatus::kRunning:
      return "running";
    case StageStatus::kBackingOff:
      return "restarting";
    case StageStatus::kExited:
      return "exited";
    case StageStatus::kGaveUp:
      return "gave up";
  }
  return "?";
}

std::string resolve_executable(const std::string& name, const std::vector<std::string>& search_dirs) {
  if (name.find('/') != std::string::npos) return is_executable_file(name) ? name : std::string();
  for (const auto& dir : search_dirs) {
    const std::string candidate = dir + "/" + name;
    if (is_executable_file(candidate)) return candidate;
  }
  const char* path = std::getenv("PATH");
  std::string rest = path != nullptr ? path : "";
  std::size_t start = 0;
  while (start <= rest.size()) {
    const std::size_t colon = rest.find(':', start);
    const std::string dir =
        rest.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (!dir.empty() && is_executable_file(dir + "/" + name)) return dir + "/" + name;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return {};
}

Supervisor::Supervisor(PipelineSpec spec, SupervisorOptions options)
    : spec_(std::move(spec)), options_(std::move(options)) {
  for (const auto& stage : spec_.stages) {
    StageRuntime runtime;
    runtime.spec = stage;
    stages_.push_back(std::move(runtime));
  }
}

Supervisor::~Supervisor() {
  if (!all_done()) (void)stop();
}

const StageRuntime* Supervisor::find(const std::string& stage) const {
  for (const auto& s : stages_)
    if (s.spec.name == stage) return &s;
  return nullptr;
}

bool Supervisor::all_done() const {
  return std::none_of(stages_.begin(), stages_.end(), [](const StageRuntime& s) {
    return s.status == StageStatus::kRunning || s.status == StageStatus::kBackingOff;
  });
}

bool Supervisor::failed() const {
  return std::any_of(stages_.begin(), stages_.end(), [](const StageRuntime& s) {
    return !s.spec.optional &&
           (s.status == StageStatus::kGaveUp || (s.status == StageStatus::kExited && s.last_exit_code != 0));
  });
}

Status Supervisor::start() {
  std::string missing;
  for (auto& stage : stages_) {
    stage.executable = resolve_executable(stage.spec.command.front(), options_.search_dirs);
    if (stage.executable.empty()) {
      missing += (missing.empty() ? "" : "; ") + spec_.source + ": stage '" + stage.spec.name +
                 "': executable '" + stage.spec.command.front() +
                 "' not found (searched --bin-dir, the "
                 "launcher's build tree and $PATH)";
    }
  }
  if (!missing.empty()) return error(StatusCode::kNotFound, missing);
  if (!options_.log_dir.empty() && ::mkdir(options_.log_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return error(StatusCode::kIoError,
                 options_.log_dir + ": cannot create the log directory: " + std::strerror(errno));
  }
  const std::int64_t now = monotonic_now_ns();
  for (auto& stage : stages_) {
    if (Status s = spawn(stage, now); !s.is_ok()) {
      (void)stop();
      return s;
    }
  }
  return Status::ok();
}

Status Supervisor::spawn(StageRuntime& stage, std::int64_t now_ns) {
  posix_spawnattr_t attr;
  posix_spawn_file_actions_t actions;
  posix_spawnattr_init(&attr);
  posix_spawn_file_actions_init(&actions);
  // Own process group (the launcher orders the shutdown, not the terminal's Ctrl-C); default signal mask and
  // dispositions (the launcher's service thread blocks the signals it handles).
  sigset_t empty, defaults;
  sigemptyset(&empty);
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2, SIGPIPE, SIGCHLD})
    sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&attr, &empty);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
  std::string log_path;
  if (!options_.log_dir.empty()) {
    log_path = options_.log_dir + "/" + stage.spec.name + ".log";
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                     0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(stage.executable.c_str()));
  for (std::size_t i = 1; i < stage.spec.command.size(); ++i)
    argv.push_back(const_cast<char*>(stage.spec.command[i].c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, stage.executable.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    return error(StatusCode::kIoError, "stage '" + stage.spec.name + "': cannot start " + stage.executable +
                                           ": " + std::strerror(rc));
  }
  {
    std::lock_guard<std::mutex> lock(live_mutex_);
    live_pids_.insert(pid);
  }
  stage.pid = pid;
  stage.status = StageStatus::kRunning;
  stage.started_ns = now_ns;
  return Status::ok();
}

void Supervisor::forget_pid(pid_t pid) {
  std::lock_guard<std::mutex> lock(live_mutex_);
  live_pids_.erase(pid);
}

void Supervisor::kill_all_now() const {
  std::lock_guard<std::mutex> lock(live_mutex_);
  for (const pid_t pid : live_pids_)
    ::kill(pid, SIGKILL);
}

void Supervisor::on_exit(StageRuntime& stage, int wait_status, std::int64_t now_ns, bool stopping,
                         std::vector<SupervisorEvent>& events) {
  const pid_t pid = stage.pid;
  forget_pid(pid);
  stage.pid = -1;
  stage.last_exit_text = describe_wait_status(wait_status, stage.last_exit_code);
  events.push_back({SupervisorEvent::Kind::kExited, stage.spec.name, pid, stage.last_exit_text});
  stage.status = StageStatus::kExited;
  if (stopping) return;
  const bool failure = stage.last_exit_code != 0;
  const bool restart = stage.spec.restart == RestartPolicy::kAlways ||
                       (stage.spec.restart == RestartPolicy::kOnFailure && failure);
  if (!restart) return;
  if (now_ns - stage.started_ns > static_cast<std::int64_t>(spec_.stable_after_s * 1e9)) {
    stage.consecutive_failures = 0;
  }
  if (stage.restarts >= spec_.max_restarts) {
    stage.status = StageStatus::kGaveUp;
    stage.gave_up_text = "restart budget of " + std::to_string(spec_.max_restarts) + " used up";
    events.push_back({SupervisorEvent::Kind::kGaveUp, stage.spec.name, pid, stage.gave_up_text});
    return;
  }
  ++stage.consecutive_failures;
  double delay = spec_.restart_backoff_s;
  for (unsigned i = 1; i < stage.consecutive_failures && delay < spec_.restart_backoff_max_s; ++i)
    delay *= 2;
  delay = std::min(delay, spec_.restart_backoff_max_s);
  stage.status = StageStatus::kBackingOff;
  stage.restart_due_ns = now_ns + static_cast<std::int64_t>(delay * 1e9);
  char text[64];
  std::snprintf(text, sizeof text, "restart %u of %u in %.1f s", stage.restarts + 1, spec_.max_restarts,
                delay);
  events.push_back({SupervisorEvent::Kind::kRestarting, stage.spec.name, pid, text});
}

std::vector<SupervisorEvent> Supervisor::poll(std::int64_t now_ns) {
  std::vector<SupervisorEvent> events;
  for (auto& stage : stages_) {
    if (stage.status == StageStatus::kRunning) {
      int wait_status = 0;
      const pid_t r = ::waitpid(stage.pid, &wait_status, WNOHANG);
      if (r == stage.pid) on_exit(stage, wait_status, now_ns, stopping_, events);
    }
    if (stage.status == StageStatus::kBackingOff && !stopping_ && now_ns >= stage.restart_due_ns) {
      ++stage.restarts;
      if (Status s = spawn(stage, now_ns); !s.is_ok()) {
        stage.status = StageStatus::kGaveUp;
        stage.gave_up_text = "restart failed: " + s.message();
        events.push_back({SupervisorEvent::Kind::kStartFailed, stage.spec.name, -1, s.message()});
      } else {
        events.push_back({SupervisorEvent::Kind::kStarted, stage.spec.name, stage.pid,
                          "restart " + std::to_string(stage.restarts)});
      }
    }
  }
  return events;
}

std::vector<SupervisorEvent> Supervisor::stop() {
  stopping_ = true;
  std::vector<SupervisorEvent> events;
  // SIGTERM to every running stage in reverse start order at once, then one stop timeout for them all: a
  // stage's exit no longer waits for the ones stopped before it.
  std::vector<StageRuntime*> stopping;
  for (auto it = stages_.rbegin(); it != stages_.rend(); ++it) {
    StageRuntime& stage = *it;
    if (stage.status == StageStatus::kBackingOff) stage.status = StageStatus::kExited;
    if (stage.status != StageStatus::kRunning) continue;
    ::kill(stage.pid, SIGTERM);
    stopping.push_back(&stage);
  }
  const std::int64_t deadline = monotonic_now_ns() + static_cast<std::int64_t>(spec_.stop_timeout_s * 1e9);
  std::vector<int> wait_status(stopping.size(), 0);
  std::vector<pid_t> reaped(stopping.size(), 0);
  for (bool waiting = true; waiting;) {
    waiting = false;
    for (std::size_t i = 0; i < stopping.size(); ++i) {
      if (reaped[i] == 0) reaped[i] = ::waitpid(stopping[i]->pid, &wait_status[i], WNOHANG);
      waiting = waiting || reaped[i] == 0;
    }
    if (!waiting || monotonic_now_ns() >= deadline) break;
    const timespec pause{0, 2'000'000};
    nanosleep(&pause, nullptr);
  }
  for (std::size_t i = 0; i < stopping.size(); ++i) {
    StageRuntime& stage = *stopping[i];
    if (reaped[i] == 0) {
      events.push_back({SupervisorEvent::Kind::kExited, stage.spec.name, stage.pid,
                        "did not stop within " + std::to_string(spec_.stop_timeout_s) + " s: SIGKILL"});
      ::kill(stage.pid, SIGKILL);
      reaped[i] = ::waitpid(stage.pid, &wait_status[i], 0);
    }
    if (reaped[i] == stage.pid) {
      on_exit(stage, wait_status[i], monotonic_now_ns(), true, events);
    } else {
      forget_pid(stage.pid);
      stage.pid = -1;
      stage.status = StageStatus::kExited;
    }
  }
  return events;
}

bool failed_for_good(const StageRuntime& stage) {
  if (stage.spec.optional) return false;
  return stage.status == StageStatus::kGaveUp ||
         (stage.status == StageStatus::kExited && stage.last_exit_code != 0 &&
          stage.spec.restart == RestartPolicy::kNever);
}

namespace {

std::string failure_reason(const StageRuntime& stage) {
  const std::string why = stage.status == StageStatus::kGaveUp ? stage.gave_up_text : "restart: never";
  return "stage '" + stage.spec.name + "' failed (" + stage.last_exit_text + ", " + why + ")";
}

}  // namespace

std::optional<RunEnd> run_end(const std::vector<StageRuntime>& stages, const std::string& exit_when,
                              bool stop_requested) {
  for (const auto& stage : stages) {
    if (!failed_for_good(stage)) continue;
    const bool own = stage.spec.name == exit_when && stage.last_exit_code != 0;
    return RunEnd{own ? stage.last_exit_code : kExitStageFailed, failure_reason(stage)};
  }
  const auto target = std::find_if(stages.begin(), stages.end(),
                                   [&](const StageRuntime& s) { return s.spec.name == exit_when; });
  const bool target_done = target != stages.end() &&
                           (target->status == StageStatus::kExited || target->status == StageStatus::kGaveUp);
  if (target_done) {
    return RunEnd{target->last_exit_code,
                  "stage '" + exit_when + "' finished (" + target->last_exit_text + ")"};
  }
  if (stop_requested) {
    if (target != stages.end())
      return RunEnd{kExitInterrupted, "stopped on request before stage '" + exit_when + "' finished"};
    return RunEnd{0, "stopped on request"};
  }
  const bool all_done = std::none_of(stages.begin(), stages.end(), [](const StageRuntime& s) {
    return s.status == StageStatus::kRunning || s.status == StageStatus::kBackingOff;
  });
  if (all_done) return RunEnd{0, "every stage finished"};
  return std::nullopt;
}

Status Supervisor::signal(const std::string& stage_name, int signal_number) {
  for (auto& stage : stages_) {
    if (stage.spec.name != stage_name) continue;
    if (stage.status != StageStatus::kRunning) {
      return error(StatusCode::kInvalidArgument, "stage '" + stage_name + "' is not running");
    }
    if (::kill(stage.pid, signal_number) != 0) {
      return error(StatusCode::kIoError, "kill " + std::to_string(stage.pid) + ": " + std::strerror(errno));
    }
    return Status::ok();
  }
  return error(StatusCode::kNotFound, "no stage '" + stage_name + "'");
}

}  // namespace usvt::launch
