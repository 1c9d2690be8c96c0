#pragma once
// Radar evidence for the offline tracker (usvt-track --det ... --radar-dir DIR --calib FILE): the sequence's
// radar CSVs (radar/<seq>/NNNNNN.csv) paired with the camera frames, projected and clustered by the same
// libraries and the same rules as usvt-run (usvt::sync's lockstep Synchronizer, usvt::cluster's Clusterer),
// so RCM offline sees the clusters usvt-run would give the tracker. A composition of stage libraries, so it
// lives with usvt-run's (library usvt::offline_radar): no stage includes another.
//
// Camera stamps: from `timestamps_path` ("frame,timestamp_ns", img1/timestamps.csv) when given, else derived
// at frame_rate_hz from the first radar scan moved back to frame 1 (the replay's rule). GPS and IMU
// (gps/<seq>.csv, imu/<seq>.csv), when given, give each frame its ego pose as in usvt-run (fusion's
// world-frame state and its position gate run in ENU with it, in the radar frame without).

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "usvt/cluster/cluster_config.hpp"
#include "usvt/cluster/clusterer.hpp"
#include "usvt/common/status.hpp"
#include "usvt/sync/sync_config.hpp"
#include "usvt/track/tracker.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::pipeline {

struct OfflineRadarOptions {
  std::string radar_dir;             // directory of NNNNNN.csv scans
  std::string calib_path;            // calibration: .yaml (calib/<seq>.yaml) or WaterScenes .txt
  std::string timestamps_path;       // optional camera stamps
  std::string gps_path;              // optional GPS fixes
  std::string imu_path;              // optional IMU samples
  std::uint32_t frames = 0;          // camera frames 1..frames
  double frame_rate_hz = 30.0;       // for derived camera stamps
  std::uint32_t image_width_px = 0;  // for a .txt calibration (it has no image size)
  std::uint32_t image_height_px = 0;
  sync::SyncConfig sync;
  cluster::ClusterConfig cluster;
};

struct OfflineRadarCounters {
  std::uint64_t radar_files = 0;
  std::uint64_t bad_files = 0;  // unreadable scans (named in the log, skipped)
  std::uint64_t bad_rows = 0;   // rows skipped by the CSV reader
  std::uint64_t radar_less_frames = 0;
  std::uint64_t clusters = 0;
};

// Reads the `sync:` section of sync_config_path and the `cluster:` section of cluster_config_path into
// options.sync and options.cluster (unknown and bad keys named with file:line); an empty path keeps the
// defaults. The first file with a problem is reported (kNotFound, kInvalidArgument).
[[nodiscard]] Status load_offline_radar_config(const std::string& sync_config_path,
                                               const std::string& cluster_config_path,
                                               OfflineRadarOptions& options);

class OfflineRadar {
 public:
  // kNotFound / kParseError naming the file for a missing or bad calibration or timestamps file; a missing
  // radar directory is kNotFound too. Every scan is read and paired here.
  [[nodiscard]] static Expected<std::unique_ptr<OfflineRadar>> open(const OfflineRadarOptions& options);

  // Sets input.stamp_ns, input.radar_available, input.clusters and input.ego for camera frame input.frame
  // (frames in increasing order, each once).
  void fill(track::FrameInput& input);

  [[nodiscard]] const OfflineRadarCounters& counters() const { return counters_; }

 private:
  explicit OfflineRadar(const cluster::ClusterConfig& config) : clusterer_(config) {}
  cluster::Clusterer clusterer_;
  std::map<std::uint32_t, SyncedFrame> frames_;  // synced frames by camera frame index
  OfflineRadarCounters counters_;
};

}  // namespace usvt::pipeline
