#pragma once
// The in-process pipeline: the same stage libraries the five DDS processes run (ingest replay, sync, detect,
// cluster, track), composed in one process without DDS. usvt-run and usvt-bench use it; the multi-process
// replay must produce the same tracks.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "usvt/cluster/cluster_config.hpp"
#include "usvt/common/status.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/track_radar_csv.hpp"
#include "usvt/detect/config.hpp"
#include "usvt/sync/sync_config.hpp"
#include "usvt/track/config.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::pipeline {

struct PipelineConfig {
  sync::SyncConfig sync;
  detect::DetectorConfig detect;
  cluster::ClusterConfig cluster;
  track::TrackerConfig track;
  bool use_radar = true;  // false: the tracker never sees clusters (camera-only baseline)
};

// Reads <dir>/sync.yaml, detect.yaml, cluster.yaml and track.yaml (the files the DDS stages read), each fully
// checked (missing/unknown keys named with file:line). Effective configurations are logged once.
Expected<PipelineConfig> load_pipeline_config(const std::string& config_dir);

struct SequenceStats {
  std::string sequence;
  std::uint64_t camera_frames = 0;
  std::uint64_t radar_scans = 0;
  std::uint64_t frames_tracked = 0;
  std::uint64_t frames_detected = 0;  // tracked frames whose detector run succeeded
  std::uint64_t radar_less_frames = 0;
  std::uint64_t detections = 0;
  std::uint64_t clusters = 0;
  std::uint64_t track_rows = 0;
  std::uint64_t detector_failures = 0;
  std::uint64_t replay_errors = 0;  // missing/corrupt files and rows skipped by the replay
  // Camera-motion compensation (track.cmc.mode): frames given the IMU estimate, of which in place of an
  // invalid image estimate (image_then_imu), and frames left uncompensated.
  std::uint64_t cmc_imu_frames = 0;
  std::uint64_t cmc_imu_fallback_frames = 0;
  std::uint64_t cmc_uncompensated_frames = 0;
  double seconds = 0.0;
};

// A track's radar position and world-frame state in one frame (fusion mode): a row of <seq>.radar.csv.
using TrackRadarRow = dataset::TrackRadarRow;

struct SequenceResult {
  std::vector<dataset::TrackRow> tracks;  // MOT rows in frame order
  std::vector<TrackRadarRow> radar;       // radar positions of those rows that have one
  SequenceStats stats;
};

// Called after every tracked frame: (frames done, frames in the sequence).
using Progress = std::function<void(std::uint64_t, std::uint64_t)>;

// Runs one sequence. The file detector reads the sequence's own det/det.txt (the configured det_path is
// replaced) and needs no images: frames come from seqinfo.ini and the camera stamps, and images are read only
// when BoT-SORT compensates camera motion from pixels (a sequence without images then runs without it, with a
// warning). Errors: the sequence cannot be opened, no calibration where radar is used, a detector that
// cannot be built, and a sequence whose every camera frame failed (missing or corrupt images, detector
// errors), so that a broken input never gives an empty result.
Expected<SequenceResult> run_sequence(const dataset::SequencePaths& paths, const PipelineConfig& config,
                                      const Progress& progress = {});

}  // namespace usvt::pipeline
