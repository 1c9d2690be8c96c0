#pragma once
// Radar and image observations of one dataset sequence for the calibration estimate: per radar scan the
// centroid and the water-plane footprint of each instance's points, and per camera frame the centre of each
// box whose id is that instance. The boxes are the ground truth's, a tracker's output, or the sequence's
// detections linked into tracks (BoxSource). A point's instance is the radar file's `instance` column when it
// has one and the boxes are the ground truth (the simulator), else it comes from associating the scan's
// clusters with the boxes of the same frame under a prior extrinsic (the dataset's files, which carry only a
// class `label`).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "usvt/calib/estimate.hpp"
#include "usvt/calib/waterline_refinement.hpp"
#include "usvt/common/status.hpp"
#include "usvt/types/calibration.hpp"

namespace usvt::calib {

// Which point of a target the radar and the image observations stand for.
enum class Anchor {
  kCentroid,   // radar: centroid of the instance's points; image: box centre
  kWaterline,  // radar: mean x, y and the low z percentile (the waterline); image: bottom centre of the box
};

// Where the radar points' instance ids come from.
enum class InstanceSource {
  kAuto,            // the radar file's instance column if any point of the sequence has one, else association
  kRadarColumn,     // the instance column only
  kBoxAssociation,  // association only (the instance column is ignored)
};

// Where the boxes and their ids come from.
enum class BoxSource {
  kGroundTruth,  // gt/gt.txt with the gt ids; rows below min_visibility are not observations
  kTracks,       // a MOT results file (frame,id,box,score,class), e.g. usvt-track's output on det.txt
  kDetections,   // det/det.txt, linked by a camera-only ByteTrack pass (detection_tracks.hpp)
};

struct ObservationOptions {
  BoxSource box_source = BoxSource::kGroundTruth;
  std::string tracks_path;     // kTracks
  double min_box_score = 0.5;  // kTracks, kDetections: boxes scored lower take part in the association only

  Anchor anchor = Anchor::kCentroid;
  double waterline_percentile = 0.1;  // kWaterline: fraction of the points' z values below the anchor height
  int min_points = 3;                 // per instance and scan
  double min_visibility = 0.5;        // ground-truth rows below are skipped
  double border_margin_px = 2.0;      // boxes touching the image border are skipped (their centre is biased)
  // Plus this fraction of the box's width (left, right) or height (top, bottom): a detector's box of a target
  // cut by the border can end short of it.
  double border_margin_frac = 0.0;
  // Footprints shrunk about their centroid by this factor: the water line of a hull with flare lies inside
  // the outline its radar returns give (1 = none).
  double footprint_scale = 1.0;
  // Box-bottom points: the footprint shrunk by this about the centre of its minimum-area rectangle (the
  // hull's water line lies inside the outline its radar returns give when the hull has flare; 1 = none).
  double waterline_scale = 1.0;
  // Box-bottom points = the shrunk corners of that rectangle with its edges fitted to the faces' returns
  // (fit_footprint_rectangle edge_fit; the nearest return is biased towards the radar by the range noise).
  bool waterline_from_rectangle = false;
  double single_face_m = 1.0;  // rectangle axes thinner than this: one face (collapse_m)
  RectangleCriterion rectangle_criterion = RectangleCriterion::kMinArea;
  // Box-bottom rectangle fitted to the returns of the instance's scans within this many ms of each scan,
  // moved along its motion (accumulate_footprint; 0 = one scan). `footprint_window_columns`: the box-centre
  // points too.
  double footprint_window_ms = 0.0;
  bool footprint_window_columns = false;

  // With boxes other than the ground truth, kAuto associates (the column's ids are the gt's) and kRadarColumn
  // is an error.
  InstanceSource instance_source = InstanceSource::kAuto;
  // Association: each scan's object points (class label >= 0 when the file has labels, else all) are
  // clustered (DBSCAN on x, y, z, association_eps_m / min_samples) and projected with this extrinsic (empty:
  // the sequence's calibration file). The gt boxes of the radar file's frame with the cluster's class that
  // hold at least min_fraction of its points (boxes grown by the gate) are candidates; the one whose bottom
  // row is nearest the cluster's water line (points moved down by comp_height) wins if the next is at least
  // row_margin further, else the cluster is ambiguous and left out. A target hidden behind a nearer one has
  // its box inside the nearer one's but its bottom higher.
  std::vector<double> association_prior;  // row-major 4x4 radar -> camera, or empty
  double association_gate_px = 30.0;
  double association_min_fraction = 0.8;
  double association_row_margin_px = 5.0;
  double association_eps_m = 2.5;
  std::size_t association_min_samples = 3;
};

struct SequenceObservations {
  std::vector<RadarObservation> radar;
  std::vector<ImageObservation> image;
  // For refine_waterline: each instance's points on the water plane per scan, and the whole boxes (the same
  // rows as `image`).
  std::vector<RadarFootprint> footprints;
  std::vector<BoxObservation> boxes;
  std::vector<std::uint32_t> box_frames;      // the camera frame (1-based) of each of `boxes`
  std::size_t scans_without_water_plane = 0;  // too few or degenerate points with comp_height: no footprints
  Calibration calibration;                    // the sequence's file: intrinsics used, extrinsic the reference
  std::size_t radar_scans = 0;
  std::size_t points_without_instance = 0;
  // Association (InstanceSource): whether it was used, and its outcome over all scans.
  bool instances_from_association = false;
  std::size_t clusters_associated = 0;
  std::size_t clusters_without_box = 0;  // no box holds half of the cluster
  std::size_t clusters_ambiguous = 0;    // two boxes hold about as many of its points
  std::size_t clusters_on_untracked_boxes = 0;
  // // kDetections: the box is a detection no track took
  // Associated points whose radar file has an instance column (kBoxAssociation on labelled files): the
  // association agrees with it, or not. With boxes other than the ground truth a point agrees when its
  // column id is the one most of its box id's points have.
  std::size_t points_association_agrees = 0;
  std::size_t points_association_disagrees = 0;
  // kDetections: detections read, and tracked boxes made from them.
  std::size_t detections_read = 0;
  std::size_t tracked_boxes = 0;
};

// kNotFound / kParseError naming the missing or bad file (dataset, seqinfo, gt, det, tracks, calibration).
[[nodiscard]] Expected<SequenceObservations> read_sequence_observations(const std::string& dataset_root,
                                                                        const std::string& sequence,
                                                                        const ObservationOptions& options);

// The association again, projected with `estimate`'s extrinsic instead of the prior, then the waterline
// refinement from `estimate` (usvt-calib --reassociate): a first estimate places the clusters better than a
// prior that is degrees off, so fewer fall between two boxes or into the wrong one. The new refinement is
// refused, and `estimate` kept, when the median absolute residual of either axis (column, row) on the new
// observations is more than 1.5 times `estimate`'s: a weakly determined solve (few targets) can drift to a
// much worse fit that, with its residual scale re-estimated each round, judges itself by its own spread.
struct Reassociation {
  SequenceObservations observations;
  Refinement refinement;  // the new refinement, or `estimate` when that was refused
  bool kept_estimate = false;
  Eigen::Vector2d estimate_spread_px = Eigen::Vector2d::Zero();  // median |residual| (column, row)
  Eigen::Vector2d refined_spread_px = Eigen::Vector2d::Zero();
};
[[nodiscard]] Expected<Reassociation> reassociate_and_refine(const std::string& dataset_root,
                                                             const std::string& sequence,
                                                             const ObservationOptions& options,
                                                             const Refinement& estimate,
                                                             const RefinementConfig& config);

}  // namespace usvt::calib
