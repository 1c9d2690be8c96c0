#pragma once
// Writes simulated sequences in the USVTrack layout through usvt::dataset's writers: seqinfo.ini, img1/*.jpg,
// img1/timestamps.csv, gt/gt.txt, det/det.txt, radar/<seq>/NNNNNN.csv, gps/<seq>.csv, imu/<seq>.csv,
// calib/<seq>.yaml and calib/<seq>/000001.txt, plus images/<split>/<seq>/usvt-sim.yaml (the effective
// scenario). Class ids are written 1-based (the dataset README's numbering).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/sim/scenario.hpp"

namespace usvt::sim {

struct GenerateOptions {
  int threads = 2;  // image rendering and encoding workers
  bool write_images = true;
  // Called from one thread after each batch of frames: (sequence, frames done, frames total).
  std::function<void(const std::string&, std::uint32_t, std::uint32_t)> progress;
};

struct SequenceReport {
  std::string name;
  std::string split;
  std::uint32_t frames = 0;
  std::size_t gt_rows = 0, det_rows = 0, radar_scans = 0, radar_points = 0, gps_fixes = 0, imu_samples = 0;
  double seconds = 0.0;        // wall time of the whole sequence
  double image_seconds = 0.0;  // wall time of rendering + encoding + writing images
};

// gt/radar_truth.csv beside gt.txt: frame,id,x_m,y_m,range_m,bearing_deg of every gt row's target (hull
// centre on the waterline) in that frame's radar frame (x forward, y left).
std::string radar_truth_path(const dataset::SequencePaths& paths);

// kIoError naming the file that could not be written; kInvalidArgument for a scenario the rig rejects.
[[nodiscard]] Expected<SequenceReport> generate_sequence(const Scenario& scenario, const std::string& root,
                                                         const GenerateOptions& options = {});

// Overrides applied to every sequence of a suite (0 = keep).
struct SuiteOverrides {
  double duration_s = 0.0;
  std::uint32_t frames = 0;
  int width_px = 0, height_px = 0;
};

// The scenarios of a named suite for a seed (sequence i gets mix_seed(seed, i)).
[[nodiscard]] Expected<std::vector<Scenario>> suite_scenarios(const std::string& suite_name,
                                                              std::uint64_t seed,
                                                              const SuiteOverrides& overrides = {});

}  // namespace usvt::sim
