#pragma once
// Offline synchronisation of one dataset sequence, without DDS: every stream is read from the dataset layout,
// replayed through a lockstep Synchronizer in stamp order, and each synced frame written as files:
//   <out>/frames.csv            one row per camera frame: stamps, pairing, flags, ego pose
//   <out>/points/NNNNNN.csv     the frame's radar points with u, v and flags (frames with radar only)
//   <out>/counters.yaml         the synchronizer's counters and the parse report's counts

#include <cstdint>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/sync/sync_config.hpp"
#include "usvt/sync/synchronizer.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::sync {

struct OfflineOptions {
  std::string dataset_root;
  std::string sequence;
  std::string out_dir;
  SyncConfig config;
  std::string calibration_file;  // empty: the sequence's calibration from the dataset layout
  bool write_points = true;
};

struct OfflineResult {
  SyncCounters counters;
  std::size_t frames_written = 0;
  std::size_t radar_files = 0;
  std::size_t radar_files_failed = 0;       // unreadable radar CSVs (reported, skipped)
  std::size_t radar_stamps_from_frame = 0;  // radar files without timestamps: stamped with their camera frame
  std::size_t bad_rows = 0;                 // rows skipped by the dataset readers
  std::vector<std::string> messages;        // first messages of the parse report
};

// kNotFound / kParseError for a missing dataset, sequence, seqinfo or calibration (never an identity
// fallback); kIoError when the output cannot be written. Missing GPS/IMU/radar streams are not errors: the
// frames say so.
[[nodiscard]] Expected<OfflineResult> run_offline(const OfflineOptions& options);

// The text written for a frame, exposed for tests and other writers.
std::string frames_csv_header();
std::string frames_csv_row(const SyncedFrame& frame);
std::string points_csv(const SyncedFrame& frame);
// "radar_less|pose_extrapolated", "" for none.
std::string sync_flag_names(std::uint32_t flags);

}  // namespace usvt::sync
