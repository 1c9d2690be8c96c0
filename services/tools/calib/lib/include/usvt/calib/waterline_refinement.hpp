#pragma once
// Joint refinement of the radar-to-camera extrinsic and the radar-camera time offset with a model of what a
// box and a radar cluster have in common.
//
// A radar cluster is not the centre of its box: the radar sees the faces turned towards it, mostly low on the
// hull, while the box bounds the whole silhouette up to the mast. Pairing cluster centroids with box centres
// biases the extrinsic by the (unknown, per-target) height and depth difference between the two, and a height
// bias of h metres is indistinguishable from a camera translation of h metres. This refinement pairs only
// quantities that stand for the same physical points:
//   - Each radar point is dropped onto the water plane (from its comp_height, the height above water the
//   radar
//     reports): the footprint of the visible faces.
//   - Box bottom (v) = the lowest image row of that footprint (the nearest waterline point; the water line
//   does
//     not depend on the target's height, and the waterline row depends on range only as f h / Z^2).
//   - Box centre (u) = the midpoint of the footprint's leftmost and rightmost columns (the visible faces span
//   the
//     silhouette of a convex hull; outward noise and inward sampling bias cancel between the two sides).
// The prediction at a box's time is interpolated linearly between the bracketing scans (box stamp - offset on
// the radar clock). The 7 parameters (rotation, translation, offset) are solved by Levenberg-Marquardt with a
// Huber loss; the offset is also profiled on a grid (the joint solve can stall in a shallow local minimum of
// the offset); boxes beyond a robust multiple of the residual spread are dropped and the solve repeated.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "usvt/common/status.hpp"
#include "usvt/types/calibration.hpp"
#include "usvt/types/geometry.hpp"

namespace usvt::calib {

// One instance's radar points of one scan, on the water plane (radar frame, radar clock).
struct RadarFootprint {
  std::int64_t stamp_ns = 0;
  int instance = -1;
  std::vector<Eigen::Vector3d> points_m;  // give the box centre column (leftmost and rightmost)
  // Give the box bottom row (the lowest image row); empty: points_m.
  std::vector<Eigen::Vector3d> waterline_m;
  std::size_t returns = 0;  // radar points it was made from (0: points_m.size())
};

// One box of one instance in one camera frame (camera clock).
struct BoxObservation {
  std::int64_t stamp_ns = 0;
  int instance = -1;
  BoxTlwh box;
};

// Residuals are scaled per axis (column, row) by their robust spread sigma = 1.4826 MAD, re-estimated after
// each round; the Huber threshold and the rejection are in units of that sigma.
struct RefinementConfig {
  double huber_sigmas = 1.5;                            // residuals beyond are weighted down (Huber)
  double outlier_sigmas = 4.0;                          // rejection: |r| > this x sigma of its axis
  double min_outlier_px = 1.0;                          // never reject below this
  int rounds = 3;                                       // solve and reject, repeated
  int max_iterations = 40;                              // LM iterations per solve
  std::int64_t max_interpolation_gap_ns = 150'000'000;  // scans further apart are not bridged
  std::int64_t max_offset_step_ns = 100'000'000;        // the offset may move at most this far from the start
  // Profile search of the offset around the start (0: none): grid of this half-width and step, then a grid of
  // a quarter step around the best; each point solves the extrinsic with the offset held.
  std::int64_t offset_search_ns = 80'000'000;
  std::int64_t offset_search_step_ns = 8'000'000;
  // The profile's costs count only the boxes with a prediction at every offset of its grid.
  bool offset_profile_common_support = true;
  std::size_t min_points = 4;  // footprint points per instance and scan
  std::size_t min_boxes = 30;
  double min_depth_m = 2.0;  // footprints with a point nearer the camera than this are skipped
  bool log_result = true;    // one info line per solve (off for repeated solves)
};

struct Refinement {
  std::array<double, 16> radar_to_camera{};  // row-major 4x4
  std::int64_t time_offset_ns = 0;           // Calibration::radar_time_offset_ns convention
  std::size_t boxes = 0;                     // boxes with a prediction at the final offset
  std::size_t inliers = 0;
  double rms_u_px = 0.0;  // over the inliers: box centre column
  double rms_v_px = 0.0;  // over the inliers: box bottom row
  double cost = 0.0;      // robust (Huber) cost per inlier box at the end
  int iterations = 0;
};

// Footprint of radar points: each point moved along the water-plane normal onto the plane. The plane is
// fitted (least squares) to the points' (x, y, z) and comp_height; kNotFound when fewer than 4 points have a
// comp_height or they are collinear or all in one plane.
struct WaterPlane {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // unit normal in the radar frame
  double radar_height_m = 0.0;                    // radar origin above the water
};
[[nodiscard]] Expected<WaterPlane> fit_water_plane(const std::vector<Eigen::Vector3d>& points_m,
                                                   const std::vector<double>& heights_m);
Eigen::Vector3d drop_to_water(const WaterPlane& plane, const Eigen::Vector3d& point_m);

// The minimum-area rectangle (in the water plane) around points on the plane: the hull outline when two
// faces are seen (an L of returns), the seen side when one is.
struct FootprintRectangle {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 2> axes{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};  // unit, in plane
  std::array<double, 2> half_extent_m{0.0, 0.0};
  [[nodiscard]] std::array<Eigen::Vector3d, 4> corners(double scale = 1.0) const;
};
// edge_fit: each edge with at least 3 nearest points is moved to their mean offset (a face's position without
// the outward bias of its extreme point); an axis thinner than collapse_m becomes the points' mean (one
// face).
// The rectangle's orientation: kMinArea, the smallest area; kEdgeVariance, the smallest sum of the variances
// of the points' distances to their nearest edge, each point counted on the axis whose edge is nearer
// (L-shape fitting). The returns of two faces (an L) have a triangle as convex hull, whose side-aligned and
// hypotenuse-aligned rectangles have the same area, so noise decides kMinArea; the edge variance is smallest
// with the edges along the faces.
enum class RectangleCriterion { kMinArea, kEdgeVariance };
FootprintRectangle fit_footprint_rectangle(const WaterPlane& plane,
                                           const std::vector<Eigen::Vector3d>& points_m,
                                           bool edge_fit = false, double collapse_m = 0.0,
                                           RectangleCriterion criterion = RectangleCriterion::kMinArea);

// One instance's footprint in one scan: its points on the water plane of that scan.
struct ScanFootprint {
  std::int64_t stamp_ns = 0;
  WaterPlane plane;
  std::vector<Eigen::Vector3d> points_m;
};
// The footprint points of every scan of `scans` (one instance, ascending stamps) within half_window_ns of
// scans[k], each moved to scans[k]'s time and water plane: the points are levelled with their scan's plane
// (which removes the ego's roll and pitch), shifted along the instance's motion in the levelled plane (a
// Theil-Sen line through the per-scan centroids over the window) and put back through scans[k]'s plane. More
// returns per footprint average the range and azimuth noise and, as the target moves across the radar's
// cells, its quantisation. half_window_ns 0: scans[k]'s own points.
std::vector<Eigen::Vector3d> accumulate_footprint(const std::vector<ScanFootprint>& scans, std::size_t k,
                                                  std::int64_t half_window_ns);

// `intrinsics` supplies K, distortion and image size; `initial` holds the starting extrinsic and offset (e.g.
// estimate()'s result). kInvalidArgument for bad config or intrinsics, kNotFound when fewer than min_boxes
// boxes have a prediction.
[[nodiscard]] Expected<Refinement> refine_waterline(const std::vector<RadarFootprint>& footprints,
                                                    const std::vector<BoxObservation>& boxes,
                                                    const Calibration& intrinsics,
                                                    const std::array<double, 16>& initial_radar_to_camera,
                                                    std::int64_t initial_offset_ns,
                                                    const RefinementConfig& config);

// One box's residual (box - prediction) for reports: column of the centre, bottom row.
struct BoxResidual {
  std::size_t box = 0;  // index into the boxes
  Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();
  double depth_m = 0.0;      // camera depth of the footprint point that gives the bottom row (earlier scan)
  double bearing_rad = 0.0;  // atan2(x, z) of that point in the camera frame
  std::size_t points = 0;    // footprint points of the earlier scan
};
// Residuals of every box with a prediction at the given extrinsic and offset (no solve).
[[nodiscard]] Expected<std::vector<BoxResidual>> waterline_residuals(
    const std::vector<RadarFootprint>& footprints, const std::vector<BoxObservation>& boxes,
    const Calibration& intrinsics, const std::array<double, 16>& radar_to_camera, std::int64_t offset_ns,
    const RefinementConfig& config);

}  // namespace usvt::calib
