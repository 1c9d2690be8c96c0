#include "usvt/dds/stage_loop.hpp"

#include "usvt/runtime/exit_codes.hpp"

namespace usvt::dds {

int exit_code(LoopEnd end) {
  return end == LoopEnd::kWaitFailed ? runtime::kExitDdsFailure : runtime::kExitOk;
}

Expected<StageLoop> StageLoop::create(Node& node) {
  auto waitset = WaitSet::create(node.participant());
  if (!waitset) return waitset.status();
  return StageLoop(node, std::make_unique<WaitSet>(std::move(*waitset)));
}

StageLoop::StageLoop(Node& node, std::unique_ptr<WaitSet> waitset)
    : node_(&node), waitset_(std::move(waitset)) {
  wake_on_stop_ = node.service().on_stop([waitset = waitset_.get()] { waitset->wake(); });
}

Status StageLoop::attach(dds_entity_t reader) {
  const Status s = waitset_->attach_reader(reader, attached_ + 1);
  if (s.is_ok()) ++attached_;
  return s;
}

runtime::CallbackRegistration StageLoop::on_reload(std::function<void()> callback) {
  return node_->service().on_reload([waitset = waitset_.get(), callback = std::move(callback)] {
    callback();
    waitset->wake();
  });
}

LoopEnd StageLoop::run(const Options& options, const PassFn& pass) {
  runtime::Service& service = node_->service();
  // Lockstep: take no input before the consumer of the output is there (its samples would be lost).
  if (options.downstream_writer != 0) {
    const Status waited = node_->wait_for_downstream(options.downstream_writer, options.downstream_readers);
    if (!waited.is_ok()) {
      if (service.stop_requested()) return LoopEnd::kNotStarted;
      log::get().error("waiting for the readers downstream: {}", waited.to_string());
      return LoopEnd::kWaitFailed;
    }
  }
  service.ready(options.ready_status);
  while (!service.stop_requested()) {
    service.heartbeat();
    auto woke = waitset_->wait(options.wait_timeout);
    if (!woke) {
      log::get().error("{}", woke.status().to_string());
      return LoopEnd::kWaitFailed;
    }
    if (pass(*woke) == Pass::kFinished) return LoopEnd::kFinished;
  }
  return LoopEnd::kStopped;
}

}  // namespace usvt::dds
