#include "usvt/runtime/service.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>

#include "usvt/common/log.hpp"
#include "usvt/runtime/allocator.hpp"
#include "usvt/runtime/crash_report.hpp"

namespace usvt::runtime {

namespace {

// Sent by ~Service to its own thread only, so the thread leaves its wait at once instead of at the next
// 100 ms wake-up (every stage's exit took that long).
int wake_signal() {
  return SIGRTMIN;
}

sigset_t handled_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  sigaddset(&set, SIGUSR1);
  sigaddset(&set, wake_signal());
  return set;
}

}  // namespace

Service::Service(std::string stage)
    : stage_(std::move(stage)), health_(stage_), last_heartbeat_ns_(monotonic_ns()) {
  (void)keep_large_allocations_in_heap();
  install_crash_report((stage_.rfind("usvt", 0) == 0 ? stage_ : "usvt-" + stage_).c_str());
  sigset_t set = handled_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
  thread_ = std::thread([this] { run(); });
}

Service::~Service() {
  exit_thread_.store(true, std::memory_order_release);
  if (thread_.joinable()) {
    (void)pthread_kill(thread_.native_handle(), wake_signal());
    thread_.join();
  }
}

void Service::request_stop() {
  if (stop_.exchange(true, std::memory_order_acq_rel)) return;
  health_.set_state(StageState::kStopping);
  (void)notifier_.stopping();
  invoke(Kind::kStop);
  stop_cv_.notify_all();
}

bool Service::wait_for_stop(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return stop_cv_.wait_for(lock, timeout, [this] { return stop_requested(); });
}

CallbackRegistration Service::add(Kind kind, std::function<void()> callback) {
  std::lock_guard<std::recursive_mutex> lock(callbacks_mutex_);
  const std::uint64_t id = next_callback_id_++;
  callbacks_.push_back({id, kind, std::move(callback)});
  return CallbackRegistration(this, id);
}

void Service::remove(std::uint64_t id) {
  std::lock_guard<std::recursive_mutex> lock(callbacks_mutex_);
  for (auto it = callbacks_.begin(); it != callbacks_.end(); ++it) {
    if (it->id == id) {
      callbacks_.erase(it);
      return;
    }
  }
}

void Service::invoke(Kind kind) {
  std::lock_guard<std::recursive_mutex> lock(callbacks_mutex_);
  for (const auto& callback : callbacks_) {
    if (callback.kind == kind) callback.fn();
  }
}

void CallbackRegistration::reset() {
  if (service_ != nullptr) service_->remove(id_);
  service_ = nullptr;
}

CallbackRegistration Service::on_stop(std::function<void()> callback) {
  return add(Kind::kStop, std::move(callback));
}

CallbackRegistration Service::on_reload(std::function<void()> callback) {
  return add(Kind::kReload, std::move(callback));
}

CallbackRegistration Service::on_user_signal(std::function<void()> callback) {
  return add(Kind::kUser, std::move(callback));
}

CallbackRegistration Service::on_forced_exit(std::function<void()> callback) {
  return add(Kind::kForcedExit, std::move(callback));
}

void Service::heartbeat() {
  last_heartbeat_ns_.store(monotonic_ns(), std::memory_order_relaxed);
}

void Service::ready(const std::string& status_text) {
  health_.set_state(StageState::kRunning);
  if (!status_text.empty()) health_.set_status(status_text);
  heartbeat();
  const std::string message = status_text.empty() ? "READY=1" : "READY=1\nSTATUS=" + status_text;
  if (auto s = notifier_.send(message); !s.is_ok()) usvt::log::get().warn("{}", s.to_string());
}

void Service::status(const std::string& text) {
  health_.set_status(text);
  (void)notifier_.status(text);
}

void Service::run() {
  const sigset_t set = handled_signals();
  const auto watchdog = notifier_.watchdog_interval();
  // Ping at half the interval systemd asked for; wake at least every 100 ms (the destructor also wakes
  // the thread with wake_signal()).
  const std::int64_t ping_every_ns = watchdog ? watchdog->count() * 1000 / 2 : 0;
  const std::int64_t wake_ns =
      ping_every_ns > 0 ? std::min<std::int64_t>(ping_every_ns / 2, 100'000'000) : 100'000'000;
  std::int64_t last_ping_ns = 0;
  while (!exit_thread_.load(std::memory_order_acquire)) {
    timespec timeout{static_cast<time_t>(wake_ns / 1'000'000'000),
                     static_cast<long>(wake_ns % 1'000'000'000)};
    const int sig = sigtimedwait(&set, nullptr, &timeout);
    if (sig == SIGINT || sig == SIGTERM) {
      if (stop_requested()) {
        usvt::log::get().warn("second stop signal: exiting at once");
        invoke(Kind::kForcedExit);
        std::_Exit(130);
      }
      usvt::log::get().info("signal {}: stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
      request_stop();
    } else if (sig == SIGHUP || sig == SIGUSR1) {
      usvt::log::get().info("signal {}", sig == SIGHUP ? "SIGHUP" : "SIGUSR1");
      invoke(sig == SIGHUP ? Kind::kReload : Kind::kUser);
    }
    if (ping_every_ns > 0) {
      const std::int64_t now = monotonic_ns();
      const bool alive = now - last_heartbeat_ns_.load(std::memory_order_relaxed) < 2 * ping_every_ns;
      if (alive && now - last_ping_ns >= ping_every_ns) {
        (void)notifier_.watchdog();
        last_ping_ns = now;
      }
    }
  }
}

}  // namespace usvt::runtime
