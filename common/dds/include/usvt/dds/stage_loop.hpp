#pragma once
// The main loop every stage process shares (the node half of Autoware's node + processor split): a waitset
// over the stage's readers, woken at a stop request (and, if asked, at SIGHUP); in lockstep, the wait for the
// downstream reader before any input is taken; ready; then heartbeat / wait / pass until stopped. The stage
// gives only its pass: take what its readers hold, convert, process, write (write_output), set its health.
//
//   auto input = dds::make_input<usvt_msg_SyncedFrame>(p, dds::topics::kSyncedFrame, qos, 8);
//   auto output = dds::make_output<usvt_msg_RadarClusters>(p, dds::topics::kClusters, qos);
//   auto loop = dds::StageLoop::create(node);
//   if (!input || !output || !loop || !loop->attach(input->reader.handle()).is_ok()) ...;  // kExitDdsSetup
//   const dds::LoopEnd end = loop->run({"clustering", output->writer.handle(), 1}, [&](const auto&) {
//     ... take, process, write ...
//     return dds::Pass::kContinue;
//   });
//   if (end == dds::LoopEnd::kStopped) logger.info("stopping after {} frames", node.health().processed());
//   return dds::exit_code(end);

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "usvt/common/log.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/node.hpp"

namespace usvt::dds {

// A stage's output: a topic and its writer, created together (the counterpart of input.hpp's Input).
template <typename T>
struct Output {
  Topic<T> topic;
  Writer<T> writer;
};

// Fails with the topic's or the writer's creation error (kDdsError naming the topic).
template <typename T>
Expected<Output<T>> make_output(const Participant& participant, const char* name, QosProfile qos,
                                int depth = 8) {
  auto topic = Topic<T>::create(participant, name);
  if (!topic) return topic.status();
  auto writer = Writer<T>::create(participant, *topic, qos, depth);
  if (!writer) return writer.status();
  return Output<T>{std::move(*topic), std::move(*writer)};
}

enum class WriteResult {
  kWritten,
  kDropped,    // the write failed: logged, counted in the health as dropped
  kCancelled,  // a stop request interrupted a write blocked by lockstep back-pressure (nothing logged)
};

// Writes one sample with the node's cancel flag.
template <typename T>
[[nodiscard]] WriteResult write_output(Node& node, Writer<T>& writer, const T& sample) {
  const Status s = writer.write(sample, node.cancel_flag());
  if (s.is_ok()) return WriteResult::kWritten;
  if (s.code() == StatusCode::kCancelled) return WriteResult::kCancelled;
  log::get().error("{}", s.to_string());
  node.health().add_dropped();
  return WriteResult::kDropped;
}

// What a pass tells the loop.
enum class Pass {
  kContinue,
  kFinished,  // the stage is done (e.g. usvt-track --exit-after-sequence): the loop ends at once
};

// Why StageLoop::run returned.
enum class LoopEnd {
  kStopped,     // a stop was requested while looping
  kFinished,    // a pass returned Pass::kFinished
  kNotStarted,  // lockstep: a stop came while waiting for the downstream readers, no pass ran
  kWaitFailed,  // the waitset's wait, or the lockstep wait for the downstream readers, failed (logged)
};

// The process exit code for `end`: runtime::kExitDdsFailure for kWaitFailed, else runtime::kExitOk.
int exit_code(LoopEnd end);

class StageLoop {
 public:
  // The attach ids of the readers whose data woke the wait (1, 2, ... in attach order), or
  // WaitSet::kWakeId for a stop or reload wake-up; empty when the wait timed out.
  using Triggered = std::vector<dds_attach_t>;
  using PassFn = std::function<Pass(const Triggered&)>;

  struct Options {
    std::string ready_status;              // the systemd STATUS text sent with READY
    dds_entity_t downstream_writer = 0;    // lockstep: wait for its readers before the first pass; 0: no wait
    std::uint32_t downstream_readers = 1;  // how many (0: no wait)
    std::chrono::milliseconds wait_timeout{200};  // longest wait between passes (and heartbeats)
  };

  // Creates the waitset and wakes it when the node's stop is requested. Fails with the waitset's creation
  // error; call after node.start().
  static Expected<StageLoop> create(Node& node);

  // Wakes the loop when `reader` has data; its attach id is the number of readers attached before it + 1.
  // Fails with Cyclone's error (the reader stays unattached).
  [[nodiscard]] Status attach(dds_entity_t reader);
  // SIGHUP: runs `callback` on the runtime's thread, then wakes the loop (the pass sees kWakeId), while the
  // registration lives: keep it after the loop and what `callback` uses, so it goes first.
  [[nodiscard]] runtime::CallbackRegistration on_reload(std::function<void()> callback);
  // Wakes the wait from any thread.
  void wake() { waitset_->wake(); }

  // Waits for the downstream readers (lockstep), signals ready, then until a stop is requested: heartbeat,
  // wait (at most options.wait_timeout), pass. Returns why it ended.
  [[nodiscard]] LoopEnd run(const Options& options, const PassFn& pass);

 private:
  StageLoop(Node& node, std::unique_ptr<WaitSet> waitset);

  Node* node_;
  // On the heap: the stop and reload callbacks keep pointing at it when the loop is moved.
  std::unique_ptr<WaitSet> waitset_;
  dds_attach_t attached_ = 0;
  // Last: unregistered (waiting for a running callback) before the waitset is destroyed.
  runtime::CallbackRegistration wake_on_stop_;
};

}  // namespace usvt::dds
