#pragma once
// The systemd notify protocol (sd_notify(3)): datagrams such as "READY=1" sent to $NOTIFY_SOCKET. Implemented
// directly on a unix datagram socket, so it needs no libsystemd; a no-op when NOTIFY_SOCKET is unset.

#include <chrono>
#include <optional>
#include <string>

#include "usvt/common/status.hpp"

namespace usvt::runtime {

class Notifier {
 public:
  // Reads NOTIFY_SOCKET ("/path" or "@abstract") and WATCHDOG_USEC (and WATCHDOG_PID) from the environment.
  Notifier();

  [[nodiscard]] bool enabled() const { return !socket_path_.empty(); }
  // Sends one state string ("READY=1", "STATUS=...", "WATCHDOG=1", "STOPPING=1"). Ok (and nothing sent) when
  // disabled; kIoError naming the socket when the send fails.
  Status send(const std::string& state) const;

  Status ready() const { return send("READY=1"); }
  Status stopping() const { return send("STOPPING=1"); }
  Status watchdog() const { return send("WATCHDOG=1"); }
  Status status(const std::string& text) const { return send("STATUS=" + text); }

  // The watchdog interval systemd expects (WatchdogSec=), if it asked for one for this process.
  [[nodiscard]] std::optional<std::chrono::microseconds> watchdog_interval() const { return watchdog_; }

 private:
  std::string socket_path_;
  std::optional<std::chrono::microseconds> watchdog_;
};

}  // namespace usvt::runtime
