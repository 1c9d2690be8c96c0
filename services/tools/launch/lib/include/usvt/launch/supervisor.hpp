#pragma once
// Starts the stage processes of a pipeline, restarts the ones that fail (with back-off and a restart budget),
// and stops them all: SIGTERM in reverse start order, then SIGKILL after the stop timeout. No DDS here.
//
//   Supervisor supervisor(spec, options);
//   USVT_RETURN_IF_ERROR(supervisor.start());
//   while (!stop) { for (auto& e : supervisor.poll()) log(e); if (supervisor.finished()) break; wait(100ms);
//   } supervisor.stop();

#include <sys/types.h>

#include <cstdint>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "usvt/launch/pipeline_file.hpp"

namespace usvt::launch {

struct SupervisorOptions {
  std::vector<std::string> search_dirs;  // where bare executable names are looked up first (then $PATH)
  std::string log_dir;                   // empty: children share the launcher's stdout/stderr
};

enum class StageStatus { kRunning, kBackingOff, kExited, kGaveUp };

struct StageRuntime {
  StageSpec spec;
  std::string executable;  // resolved path
  StageStatus status = StageStatus::kExited;
  pid_t pid = -1;
  unsigned restarts = 0;
  unsigned consecutive_failures = 0;
  int last_exit_code = 0;      // exit status, or 128 + signal
  std::string last_exit_text;  // "exit 0", "killed by SIGKILL"
  std::string gave_up_text;    // why it is not restarted: "restart budget of 0 used up", a start error
  std::int64_t started_ns = 0;
  std::int64_t restart_due_ns = 0;
};

struct SupervisorEvent {
  enum class Kind { kStarted, kExited, kRestarting, kGaveUp, kStartFailed } kind;
  std::string stage;
  pid_t pid = -1;
  std::string text;
};

// Finds `name` as given (if it has a '/'), else in `search_dirs`, else on $PATH; empty if not executable.
std::string resolve_executable(const std::string& name, const std::vector<std::string>& search_dirs);

class Supervisor {
 public:
  Supervisor(PipelineSpec spec, SupervisorOptions options);
  ~Supervisor();  // stops what still runs
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Resolves every executable (all are checked before anything starts) and starts the stages in order.
  [[nodiscard]] Status start();
  // Reaps exited children, schedules and performs restarts. `now_ns` is monotonic time.
  std::vector<SupervisorEvent> poll(std::int64_t now_ns);
  // SIGTERM to every running stage, in reverse start order, then waits for all of them up to one stop
  // timeout and SIGKILLs the rest. Returns the events.
  std::vector<SupervisorEvent> stop();
  // Sends a signal to one stage (tests and the fault-injection option use it).
  [[nodiscard]] Status signal(const std::string& stage, int signal_number);
  // SIGKILL to every stage process not yet reaped. Safe from another thread (a forced exit of the launcher:
  // its children must not outlive it).
  void kill_all_now() const;

  [[nodiscard]] const std::vector<StageRuntime>& stages() const { return stages_; }
  [[nodiscard]] const StageRuntime* find(const std::string& stage) const;
  // True once no stage runs or waits for a restart.
  [[nodiscard]] bool all_done() const;
  // True when a non-optional stage was given up on.
  [[nodiscard]] bool failed() const;

 private:
  Status spawn(StageRuntime& stage, std::int64_t now_ns);
  void on_exit(StageRuntime& stage, int wait_status, std::int64_t now_ns, bool stopping,
               std::vector<SupervisorEvent>& events);

  void forget_pid(pid_t pid);

  PipelineSpec spec_;
  SupervisorOptions options_;
  std::vector<StageRuntime> stages_;
  bool stopping_ = false;
  mutable std::mutex live_mutex_;
  std::set<pid_t> live_pids_;  // started and not yet reaped (kill_all_now)
};

[[nodiscard]] const char* to_string(StageStatus status);

// True when a non-optional stage will not run again after a failure: its restart budget is used up (or its
// restart failed), or it failed under `restart: never`. The pipeline cannot finish without it.
[[nodiscard]] bool failed_for_good(const StageRuntime& stage);

// How a run ends, and the launcher's exit status.
struct RunEnd {
  int exit_code = 0;
  std::string reason;  // names the stage that decided it
};
constexpr int kExitStageFailed = 1;    // a stage failed for good (not the --exit-when stage)
constexpr int kExitInterrupted = 130;  // stopped (SIGINT/SIGTERM) before the --exit-when stage finished

// Decides whether the run is over: a stage failed for good (exit 1, or the --exit-when stage's own status),
// a stop was requested (130 if `exit_when` names a stage that has not finished, else 0), the `exit_when`
// stage exited (its status), or every stage is done (0). nullopt while the run goes on.
[[nodiscard]] std::optional<RunEnd> run_end(const std::vector<StageRuntime>& stages,
                                            const std::string& exit_when, bool stop_requested);

}  // namespace usvt::launch
