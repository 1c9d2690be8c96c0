#pragma once
// Live mode of usvt-ingest: every enabled source (camera, radar, IMU, GPS) runs in a thread of its own and
// publishes onto the sensor topics until the process is asked to stop.

#include <chrono>

#include "usvt/dds/node.hpp"
#include "usvt/ingest/config.hpp"

namespace usvt::ingest_node {

// Matched readers to wait for before the sources start (0: do not wait, as a live sensor does by default).
struct LiveReaderWaits {
  unsigned camera = 0;
  unsigned radar = 0;
  unsigned nav = 0;  // GPS and IMU each
  std::chrono::milliseconds timeout{30000};
};

// Runs the given sources (any RadarSource/ImuSource/GpsSource implementation, e.g. a vendor driver; null
// ones are off) until a stop is requested. `config` gives the latencies and camera settings reported in
// health. The node must have been started. Returns the process exit code.
int run_live(dds::Node& node, const ingest::LiveConfig& config, ingest::LiveSources sources,
             const LiveReaderWaits& waits, bool quiet);

}  // namespace usvt::ingest_node
