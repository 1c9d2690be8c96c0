#pragma once
// Typed configuration of the ingest stage (deploy/config/ingest.yaml; every key documented in
// docs/ingest.md). Command-line options of the process override these after loading.

#include <memory>
#include <string>

#include "usvt/common/config.hpp"
#include "usvt/common/status.hpp"
#include "usvt/ingest/flow_window.hpp"
#include "usvt/ingest/live_camera.hpp"
#include "usvt/ingest/live_sources.hpp"
#include "usvt/ingest/replay_clock.hpp"
#include "usvt/ingest/replay_source.hpp"
#include "usvt/ingest/ros2_config.hpp"

namespace usvt::ingest {

enum class IngestMode { kReplay, kLive };

struct ReplayConfig {
  std::string dataset_root;          // dataset root (images/, radar/, gps/, imu/)
  std::string sequence;              // sequence name
  ReplayClockConfig clock;           // pacing: realtime | lockstep, rate
  ReplayOptions options;             // window, passes (loop: 0), read-ahead, streams
  double progress_interval_s = 1.0;  // terminal progress line period; 0: off
  FlowConfig flow;                   // lockstep: frames in flight beyond the tracker's last output
};

struct LiveConfig {
  bool camera_enabled = false;
  LiveCameraConfig camera;
  bool radar_enabled = false;
  UdpRadarConfig radar;
  bool imu_enabled = false;
  UdpImuConfig imu;
  bool gps_enabled = false;
  NmeaGpsConfig gps;
  Ros2LiveConfig ros2;  // ROS 2 topics instead of a device or UDP port (opened by the process, over DDS)
};

struct IngestConfig {
  IngestMode mode = IngestMode::kReplay;
  ReplayConfig replay;
  LiveConfig live;
};

// The live sources a LiveConfig enables (disabled ones stay null; the ROS 2 ones, which need the DDS
// participant, are opened by the process). A serial GPS device that is absent at
// start is retried by the source; a UDP port that cannot be bound is an error naming it.
struct LiveSources {
  std::unique_ptr<CameraSource> camera;
  std::unique_ptr<RadarSource> radar;
  std::unique_ptr<ImuSource> imu;
  std::unique_ptr<GpsSource> gps;
};
[[nodiscard]] Expected<LiveSources> open_live_sources(const LiveConfig& config);

// Reads the "ingest" subtree; every problem is recorded in `reader` (call reader.finish() afterwards, it also
// reports unknown keys). Domain checks (rate > 0, ports, quality) are recorded with reader.reject().
IngestConfig load_ingest_config(config::ConfigReader& reader);
// Whole file: load, finish, and the typed result or every problem at once (file:line, key).
Expected<IngestConfig> load_ingest_config_file(const std::string& path);

}  // namespace usvt::ingest
