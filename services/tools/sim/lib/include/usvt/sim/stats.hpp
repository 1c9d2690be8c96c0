#pragma once
// Statistics of a dataset root in the paper's Table format, and the radar-on-image figure. Works on any
// dataset in the USVTrack layout (simulated or real), reading through usvt::dataset.

#include <array>
#include <cstdint>
#include <string>

#include "usvt/common/status.hpp"
#include "usvt/dataset/parse_report.hpp"

namespace usvt::sim {

struct ClassStats {
  std::uint64_t camera_frames = 0;   // frames with at least one object of the class
  std::uint64_t camera_objects = 0;  // gt rows
  std::uint64_t camera_ids = 0;      // distinct (sequence, id)
  std::uint64_t radar_frames = 0;    // scans with at least one labelled object of the class
  std::uint64_t radar_objects = 0;   // (scan, instance) pairs
  std::uint64_t radar_ids = 0;
  std::uint64_t radar_points = 0;  // labelled points
  double power_sum_db = 0.0;       // over labelled points
  double speed_sum_mps = 0.0;      // over objects: |mean comp_velocity of its points|
  [[nodiscard]] double mean_points() const {
    return radar_objects ? double(radar_points) / double(radar_objects) : 0.0;
  }
  [[nodiscard]] double mean_power_db() const {
    return radar_points ? power_sum_db / double(radar_points) : 0.0;
  }
  [[nodiscard]] double mean_speed_mps() const {
    return radar_objects ? speed_sum_mps / double(radar_objects) : 0.0;
  }
};

struct DatasetStats {
  std::uint64_t sequences = 0;
  std::uint64_t train_sequences = 0;
  std::uint64_t test_sequences = 0;
  std::uint64_t frames = 0;  // camera frames in seqinfo
  std::uint64_t radar_scans = 0;
  ClassStats overall;                   // frames counted once per frame with any class
  std::array<ClassStats, 3> per_class;  // ship, boat, vessel
  double duration_s = 0.0;
};

// Reads every sequence of `root` (optionally only one split: "train"/"test"/""). Bad rows go to `report`.
[[nodiscard]] Expected<DatasetStats> compute_stats(const std::string& root, const std::string& split = "",
                                                   dataset::ParseReport* report = nullptr);
// Markdown table like the paper's "Dataset statistics" table.
std::string format_stats_markdown(const DatasetStats& stats);

// Draws frame `frame` of `sequence` with its gt boxes and radar points (colour = range 0..200 m, jet; radius
// = power) and writes a JPEG no wider than max_width_px. Uses the nearest frame with a radar file.
[[nodiscard]] Status draw_radar_overlay(const std::string& root, const std::string& sequence,
                                        std::uint32_t frame, const std::string& out_path,
                                        int max_width_px = 960);

}  // namespace usvt::sim
