#pragma once
// Image positions of radar points for pictures. A radar CSV straight from a sensor has no u, v columns; the
// pictures then project its points with the sequence's calibration, as usvt-sync does (usvt::geometry's
// CameraModel, calibration found by usvt::dataset::load_calibration). Points whose file carries u, v keep
// them (they are the dataset's own projection).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/geometry/camera_model.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::viz {

// Where the points' image positions came from, summed over the scans given.
struct UvFill {
  std::size_t from_file = 0;        // had u, v in the CSV (kept)
  std::size_t projected = 0;        // projected with the calibration, inside the image
  std::size_t behind_camera = 0;    // projected: behind the camera, not drawn
  std::size_t outside_image = 0;    // projected: outside the image, not drawn
  std::size_t no_calibration = 0;   // no u, v and no usable calibration: not drawn
  std::string calibration_problem;  // the first reason for no_calibration, e.g. the paths tried

  void add(const UvFill& other);
  // "R radar points: F with the CSV's u,v, P projected with the calibration, B behind the camera, O outside
  // the image, N skipped (no calibration: <why>)"; parts that are 0 are left out.
  [[nodiscard]] std::string summary() const;
};

// Projects the points without kPointHasUv through `camera` (setting u, v and the flags as
// CameraModel::project_points does). With `camera` null every such point counts as no_calibration, with
// `calibration_problem` as the reason.
UvFill fill_missing_uv(std::vector<RadarPoint>& points, const geometry::CameraModel* camera,
                       const std::string& calibration_problem = {});

// The sequence's camera model for `frame` (calib/<seq>.yaml, else calib/<seq>/NNNNNN.txt); the error names
// the files tried or the file that is wrong.
Expected<geometry::CameraModel> sequence_camera(const dataset::SequencePaths& paths,
                                                const dataset::SeqInfo& info, std::uint32_t frame);

}  // namespace usvt::viz
