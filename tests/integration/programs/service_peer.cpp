// Test peer: a Service that reports READY=1 and runs until SIGTERM/SIGINT. Usage: usvt_test_service_peer
#include "usvt/common/log.hpp"
#include "usvt/runtime/service.hpp"

int main() {
  usvt::runtime::Service service("test-peer");
  usvt::log::init("test-peer");
  service.ready("waiting for a stop signal");
  while (!service.wait_for_stop(std::chrono::milliseconds(100)))
    service.heartbeat();
  return 0;
}
