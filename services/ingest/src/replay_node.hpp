#pragma once
// Replay mode of usvt-ingest: a dataset sequence onto the sensor topics in timestamp order, paced in real
// time or in lockstep (with flow control against the tracker's output), then an end-of-sequence.
//
// Looping in lockstep: one continued stream (stamps keep increasing, frame indices repeat per pass) with a
// single end-of-sequence after the last pass. At a pass boundary the next pass's camera frames are held back
// (its radar, GPS and IMU samples go on, which the synchroniser needs to release the last frames) until the
// tracker has published every frame of the pass, so no stage ever joins frames of two passes.

#include <chrono>
#include <cstdint>

#include "usvt/dds/node.hpp"
#include "usvt/ingest/config.hpp"

namespace usvt::ingest_node {

// Matched readers to wait for before the first sample (0: do not wait for that topic).
struct ReplayReaderWaits {
  unsigned camera = 2;
  unsigned radar = 1;
  unsigned nav = 1;   // GPS and IMU each
  unsigned eos = 1;   // end-of-sequence
  unsigned info = 1;  // lockstep: sequence-info readers, which acknowledge it before the first sample
  std::chrono::milliseconds timeout{30000};
};

struct ReplayRunOptions {
  ReplayReaderWaits waits;
  std::int64_t wall_epoch_ns = 0;  // real time: the replay's wall-clock start [ns since 1970]; 0: now
  bool quiet = false;              // no progress line on the terminal
};

// Opens `config`'s sequence, starts the node (which must not have been started), publishes the sequence info,
// waits for the consumers and replays the sequence until its end or a stop. Returns the process exit code:
// 0, 2 (the source cannot be opened or flow control created), 3 (DDS set-up), 4 (readers missing).
int run_replay(dds::Node& node, const ingest::ReplayConfig& config, bool lockstep,
               const ReplayRunOptions& options);

}  // namespace usvt::ingest_node
