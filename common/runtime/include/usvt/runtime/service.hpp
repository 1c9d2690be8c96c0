#pragma once
// The runtime every usvt process uses: graceful stop on SIGINT/SIGTERM, SIGHUP (reload) and SIGUSR1
// callbacks, the systemd notify protocol (READY/STATUS/WATCHDOG/STOPPING) and the stage's health. No DDS in
// here.
//
//   usvt::runtime::Service service("track");      // first thing in main(), before any thread starts
//   service.on_stop([&] { waitset.wake(); });
//   ... create DDS entities, wait for inputs ...
//   service.ready("tracking");
//   while (!service.stop_requested()) { service.heartbeat(); ... }

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "usvt/runtime/health.hpp"
#include "usvt/runtime/notify.hpp"

namespace usvt::runtime {

class Service;

// Keeps a callback registered while it lives: declare it after the objects the callback uses, so it is
// unregistered (waiting for a running call to finish) before they are destroyed.
class [[nodiscard]] CallbackRegistration {
 public:
  CallbackRegistration() = default;
  CallbackRegistration(Service* service, std::uint64_t id) : service_(service), id_(id) {}
  ~CallbackRegistration() { reset(); }
  CallbackRegistration(const CallbackRegistration&) = delete;
  CallbackRegistration& operator=(const CallbackRegistration&) = delete;
  CallbackRegistration(CallbackRegistration&& other) noexcept : service_(other.service_), id_(other.id_) {
    other.service_ = nullptr;
  }
  CallbackRegistration& operator=(CallbackRegistration&& other) noexcept {
    if (this != &other) {
      reset();
      service_ = other.service_;
      id_ = other.id_;
      other.service_ = nullptr;
    }
    return *this;
  }
  void reset();

 private:
  Service* service_ = nullptr;
  std::uint64_t id_ = 0;
};

class Service {
 public:
  // Blocks SIGINT, SIGTERM, SIGHUP and SIGUSR1 in the calling thread (threads created later inherit the mask)
  // and starts the thread that handles them and pings the systemd watchdog. A second SIGINT/SIGTERM while
  // stopping exits the process at once (status 130), after the on_forced_exit callbacks.
  explicit Service(std::string stage);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  [[nodiscard]] bool stop_requested() const { return stop_.load(std::memory_order_acquire); }
  void request_stop();
  // Blocks until a stop is requested or the timeout passes; true if stopping.
  bool wait_for_stop(std::chrono::milliseconds timeout);

  // Callbacks run on the runtime's thread, never in signal context, while their registration lives.
  CallbackRegistration on_stop(std::function<void()> callback);
  CallbackRegistration on_reload(std::function<void()> callback);       // SIGHUP
  CallbackRegistration on_user_signal(std::function<void()> callback);  // SIGUSR1
  // Just before the exit at a second stop signal (e.g. a launcher killing its children).
  CallbackRegistration on_forced_exit(std::function<void()> callback);

  // The main loop is alive: watchdog pings are sent only while heartbeats keep coming (within the interval).
  void heartbeat();
  // READY=1 (and STATUS=text), health state running.
  void ready(const std::string& status_text = "");
  void status(const std::string& text);

  [[nodiscard]] Health& health() { return health_; }
  [[nodiscard]] const Notifier& notifier() const { return notifier_; }
  [[nodiscard]] const std::string& stage() const { return stage_; }

 private:
  friend class CallbackRegistration;
  enum class Kind { kStop, kReload, kUser, kForcedExit };
  CallbackRegistration add(Kind kind, std::function<void()> callback);
  void remove(std::uint64_t id);
  void invoke(Kind kind);
  void run();

  std::string stage_;
  Notifier notifier_;
  Health health_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> exit_thread_{false};
  std::atomic<std::int64_t> last_heartbeat_ns_;
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  std::recursive_mutex callbacks_mutex_;  // held while callbacks run, so removal waits for a running one
  struct Callback {
    std::uint64_t id;
    Kind kind;
    std::function<void()> fn;
  };
  std::vector<Callback> callbacks_;
  std::uint64_t next_callback_id_ = 1;
  std::thread thread_;
};

}  // namespace usvt::runtime
