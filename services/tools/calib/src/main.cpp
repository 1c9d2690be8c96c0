// usvt-calib: estimates the radar-to-camera extrinsic and the radar-camera time offset of a sequence from
// radar instances and image boxes (ground truth, a tracker's output, or the sequence's detections linked into
// tracks), and reports the reprojection error. Stage 1: PnP of instance centroids against box centres over a
// grid of offsets (a start); stage 2 (unless --method pnp): the joint waterline refinement
// (usvt/calib/waterline_refinement.hpp), repeated after associating the radar clusters again with its
// estimate when the instances come from the association.
//   usvt-calib --dataset ROOT --seq NAME [--out calib.yaml] [--truth calib.yaml] [--method pnp|waterline]

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "usvt/calib/estimate.hpp"
#include "usvt/calib/sequence_observations.hpp"
#include "usvt/calib/target_jackknife.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/calibration_io.hpp"
#include "usvt/geometry/angles.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace {

namespace calib = usvt::calib;

// The command line, as given; resolve_options() turns the names into the library's enums and configs.
struct Options {
  std::string root, sequence, out_path, truth_path, log_level = "info";
  calib::ObservationOptions obs = default_observation_options();
  calib::EstimationConfig estimation;
  calib::RefinementConfig refinement;
  double offset_min_ms = -200.0, offset_max_ms = 200.0;              // [ms]
  double coarse_step_ms = std::numeric_limits<double>::quiet_NaN();  // [ms]; NaN: by --method
  std::string boxes = "gt";
  double border_margin_frac = std::numeric_limits<double>::quiet_NaN();  // NaN: by --boxes
  int reassociate_rounds = 1;
  std::string write_boxes_path;
  std::string instances = "auto";
  std::string association_prior_path;
  std::string rectangle_criterion = "area";
  std::string anchor = "centroid";
  double truth_offset_ms = std::numeric_limits<double>::quiet_NaN();  // [ms]
  std::string method = "waterline";
  double profile_half_width_ms = 0.0, profile_step_ms = 2.0;  // [ms]
  std::string residuals_path;
  bool jackknife = true;
  double warn_translation_sd_m = 0.1;  // [m]
  std::size_t min_targets = 3;
  bool print_curve = false;

  static calib::ObservationOptions default_observation_options() {
    calib::ObservationOptions o;
    o.waterline_scale = 0.9;            // the simulator's hulls (docs/calibration.md)
    o.waterline_from_rectangle = true;  // the best of the variants measured there
    return o;
  }
};

// The estimate the tool reports: stage 1's, or the waterline refinement's when it ran.
struct Result {
  std::array<double, 16> radar_to_camera{};
  std::int64_t time_offset_ns = 0;
  std::optional<calib::Refinement> refined;
};

usvt::Expected<usvt::Calibration> read_calibration_file(const std::string& path) {
  return path.size() > 4 && path.substr(path.size() - 4) == ".txt"
             ? usvt::dataset::read_calibration_txt(path)
             : usvt::dataset::read_calibration_yaml(path);
}

void add_options(CLI::App& app, Options& o) {
  app.add_option("--dataset", o.root, "dataset root")->required();
  app.add_option("--seq", o.sequence, "sequence name")->required();
  app.add_option("--out", o.out_path, "write the estimated calibration (YAML form) here");
  app.add_option("--truth", o.truth_path, "reference calibration (YAML or .txt) to compare with");
  app.add_option("--offset-min-ms", o.offset_min_ms, "time offset search start [ms]");
  app.add_option("--offset-max-ms", o.offset_max_ms, "time offset search end [ms]");
  app.add_option(
      "--coarse-step-ms", o.coarse_step_ms,
      "stage 1 offset grid step [ms] (default 20 with --method waterline, which searches again, else 5)");
  app.add_option("--inlier-px", o.estimation.inlier_threshold_px,
                 "RANSAC inlier threshold and cost truncation [px]");
  app.add_option("--min-points", o.obs.min_points, "radar points per instance and scan");
  app.add_option("--min-visibility", o.obs.min_visibility, "ground-truth visibility threshold");
  app.add_option("--footprint-scale", o.obs.footprint_scale,
                 "waterline: shrink each radar footprint about its centroid by this (hull flare)");
  app.add_option("--waterline-scale", o.obs.waterline_scale,
                 "waterline: box-bottom points = footprint shrunk by this about its rectangle centre (hull "
                 "flare; 1: wall-sided)");
  app.add_flag("--waterline-rectangle,!--no-waterline-rectangle", o.obs.waterline_from_rectangle,
               "waterline: box-bottom points = corners of the footprint's face-fitted rectangle (default; "
               "--no-waterline-rectangle: the footprint's returns)");
  app.add_option("--boxes", o.boxes,
                 "image boxes: gt (gt/gt.txt), det (det/det.txt linked into tracks by a camera-only "
                 "ByteTrack) or tracks (--tracks FILE, a MOT results file with track ids)")
      ->check(CLI::IsMember({"gt", "det", "tracks"}));
  app.add_option("--tracks", o.obs.tracks_path,
                 "MOT results file (frame,id,left,top,width,height,score,class,...) for --boxes tracks");
  app.add_option("--min-box-score", o.obs.min_box_score,
                 "--boxes det|tracks: boxes scored lower are only used to associate, not as observations");
  app.add_option("--border-margin-frac", o.border_margin_frac,
                 "boxes nearer the image border than 2 px + this x their size are skipped (default 0.15 with "
                 "--boxes det|tracks, whose boxes of cut targets can end short of the border, else 0)");
  app.add_option("--reassociate", o.reassociate_rounds,
                 "waterline, instances by association: associate again this many times with the estimate as "
                 "the prior, each followed by the refinement (0: none)");
  app.add_option("--write-boxes", o.write_boxes_path,
                 "write the boxes used as observations, with their ids, as MOT result rows here (readable "
                 "by --tracks)");
  app.add_option(
         "--instances", o.instances,
         "radar point instances: auto (the radar files' instance column with gt boxes, else associate), "
         "radar (the column only, gt boxes only) or associate (clusters matched to the boxes of their "
         "frame)")
      ->check(CLI::IsMember({"auto", "radar", "associate"}));
  app.add_option("--association-prior", o.association_prior_path,
                 "calibration file (YAML or .txt) whose extrinsic projects the clusters for the association "
                 "(default: the sequence's own)");
  app.add_option("--association-min-fraction", o.obs.association_min_fraction,
                 "association: share of a cluster's points a box must hold");
  app.add_option("--association-row-margin-px", o.obs.association_row_margin_px,
                 "association: the nearest box bottom must beat the next by this [px]");
  app.add_option("--association-eps-m", o.obs.association_eps_m, "association: DBSCAN radius [m]");
  app.add_option("--association-gate-px", o.obs.association_gate_px,
                 "association: a box grown by this holds a cluster's projected points [px]");
  app.add_option("--single-face-m", o.obs.single_face_m,
                 "waterline rectangle: an axis thinner than this is one face [m]");
  app.add_option("--footprint-window-ms", o.obs.footprint_window_ms,
                 "waterline rectangle from the instance's returns of the scans within this of each scan, "
                 "moved along its motion (0: one scan) [ms]")
      ->check(CLI::Range(0.0, 2000.0));
  app.add_flag("--footprint-window-columns", o.obs.footprint_window_columns,
               "the box-centre columns from those returns too");
  app.add_option("--rectangle-criterion", o.rectangle_criterion,
                 "waterline rectangle orientation: area (smallest) or edge-variance (L-shape fit)")
      ->check(CLI::IsMember({"area", "edge-variance"}));
  app.add_option("--anchor", o.anchor,
                 "centroid (radar centroid - box centre) or waterline (low radar point - box bottom)")
      ->check(CLI::IsMember({"centroid", "waterline"}));
  app.add_option("--truth-offset-ms", o.truth_offset_ms,
                 "true time offset when --truth's file does not hold it [ms]");
  app.add_option("--method", o.method, "pnp (stage 1 only) or waterline (stage 1, then the joint refinement)")
      ->check(CLI::IsMember({"pnp", "waterline"}));
  app.add_option("--huber-sigmas", o.refinement.huber_sigmas,
                 "waterline refinement: Huber threshold [robust sigmas of the residuals]");
  app.add_option("--outlier-sigmas", o.refinement.outlier_sigmas,
                 "waterline refinement: rejection at this many robust sigmas");
  app.add_option("--max-iterations", o.refinement.max_iterations,
                 "waterline refinement: LM iterations per round");
  app.add_option("--rounds", o.refinement.rounds, "waterline refinement: solve/reject rounds");
  app.add_option("--profile-offset-ms", o.profile_half_width_ms,
                 "waterline: also print the cost with the offset held at the result +- this [ms]");
  app.add_option("--profile-step-ms", o.profile_step_ms, "step of --profile-offset-ms [ms]");
  app.add_option("--residuals", o.residuals_path,
                 "waterline: write each box's residual at --truth's extrinsic and offset (CSV) here");
  app.add_flag(
      "--jackknife,!--no-jackknife", o.jackknife,
      "waterline: repeat the refinement with each target left out and print the spread (default on)");
  app.add_option("--warn-translation-sd-m", o.warn_translation_sd_m,
                 "waterline: warn when the jackknife's translation sd exceeds this [m]");
  app.add_option("--min-targets", o.min_targets,
                 "waterline: refuse sequences with fewer targets (with boxes and radar) than this");
  app.add_flag("--print-curve", o.print_curve, "print the coarse offset search (offset, cost, pairs)");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error");
}

// The option names into the library's enums and configs, the defaults that depend on other options, and the
// association prior read from its file. Logs the problem and returns false on a bad combination or file.
[[nodiscard]] bool resolve_options(Options& o) {
  o.obs.anchor = o.anchor == "waterline" ? calib::Anchor::kWaterline : calib::Anchor::kCentroid;
  o.obs.rectangle_criterion = o.rectangle_criterion == "edge-variance"
                                  ? calib::RectangleCriterion::kEdgeVariance
                                  : calib::RectangleCriterion::kMinArea;
  o.estimation.offset_min_ns = static_cast<std::int64_t>(o.offset_min_ms * 1e6);
  o.estimation.offset_max_ns = static_cast<std::int64_t>(o.offset_max_ms * 1e6);
  if (std::isnan(o.coarse_step_ms)) o.coarse_step_ms = o.method == "waterline" ? 20.0 : 5.0;
  o.estimation.coarse_step_ns = static_cast<std::int64_t>(o.coarse_step_ms * 1e6);

  o.obs.box_source = o.boxes == "det"      ? calib::BoxSource::kDetections
                     : o.boxes == "tracks" ? calib::BoxSource::kTracks
                                           : calib::BoxSource::kGroundTruth;
  o.obs.border_margin_frac =
      std::isnan(o.border_margin_frac) ? (o.boxes == "gt" ? 0.0 : 0.15) : o.border_margin_frac;
  if (o.boxes == "tracks" && o.obs.tracks_path.empty()) {
    usvt::log::get().error("--boxes tracks needs --tracks FILE");
    return false;
  }
  o.obs.instance_source = o.instances == "radar"       ? calib::InstanceSource::kRadarColumn
                          : o.instances == "associate" ? calib::InstanceSource::kBoxAssociation
                                                       : calib::InstanceSource::kAuto;
  if (!o.association_prior_path.empty()) {
    auto prior = read_calibration_file(o.association_prior_path);
    if (!prior) {
      usvt::log::get().error("{}", prior.status().to_string());
      return false;
    }
    o.obs.association_prior.assign(prior->radar_to_camera.begin(), prior->radar_to_camera.end());
  }
  return true;
}

void print_association_agreement(const calib::SequenceObservations& obs) {
  if (obs.points_association_agrees + obs.points_association_disagrees > 0) {
    std::printf("  against the radar files' instance column: %zu points agree, %zu disagree\n",
                obs.points_association_agrees, obs.points_association_disagrees);
  }
}

void print_observations(const Options& o, const calib::SequenceObservations& obs) {
  std::printf("sequence %s: %zu radar scans, %zu instance centroids, %zu boxes\n", o.sequence.c_str(),
              obs.radar_scans, obs.radar.size(), obs.image.size());
  if (o.obs.box_source == calib::BoxSource::kDetections) {
    std::printf("boxes: %zu detections, %zu of them in tracks (camera-only ByteTrack)\n", obs.detections_read,
                obs.tracked_boxes);
  }
  if (obs.instances_from_association) {
    std::printf(
        "radar instances by association with the %s boxes: %zu clusters matched, %zu without a box, %zu "
        "ambiguous, %zu on untracked detections\n",
        o.boxes.c_str(), obs.clusters_associated, obs.clusters_without_box, obs.clusters_ambiguous,
        obs.clusters_on_untracked_boxes);
    print_association_agreement(obs);
  }
}

// The boxes used as observations as MOT result rows (--write-boxes).
[[nodiscard]] bool write_boxes(const std::string& path, const calib::SequenceObservations& obs) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    usvt::log::get().error("{}: cannot open for writing", path);
    return false;
  }
  for (std::size_t i = 0; i < obs.boxes.size(); ++i) {
    const auto& b = obs.boxes[i];
    std::fprintf(f, "%u,%d,%.2f,%.2f,%.2f,%.2f,1,-1,-1,-1\n", obs.box_frames[i], b.instance, b.box.left,
                 b.box.top, b.box.width, b.box.height);
  }
  std::fclose(f);
  return true;
}

// --reassociate: the association again with the refinement `r` instead of the prior, then the refinement from
// it; replaces `r` and `obs` with the round's results.
[[nodiscard]] bool reassociate(const Options& o, calib::SequenceObservations& obs, calib::Refinement& r) {
  for (int round = 0; obs.instances_from_association && round < o.reassociate_rounds; ++round) {
    auto again = calib::reassociate_and_refine(o.root, o.sequence, o.obs, r, o.refinement);
    if (!again) {
      usvt::log::get().error("{}", again.status().to_string());
      return false;
    }
    const calib::SequenceObservations& obs2 = again->observations;
    std::printf("association %d, with the estimate: %zu clusters matched, %zu without a box, %zu ambiguous\n",
                round + 2, obs2.clusters_associated, obs2.clusters_without_box, obs2.clusters_ambiguous);
    print_association_agreement(obs2);
    std::printf(
        "  median |residual| (column, row) on these boxes: previous estimate %.3f, %.3f px; refined "
        "again %.3f, %.3f px: %s\n",
        again->estimate_spread_px.x(), again->estimate_spread_px.y(), again->refined_spread_px.x(),
        again->refined_spread_px.y(), again->kept_estimate ? "previous kept" : "refined kept");
    if (again->kept_estimate) {
      usvt::log::get().warn(
          "{}: the refinement after association {} spreads the residuals more than 1.5 times "
          "(column {:.3f} against {:.3f} px, row {:.3f} against {:.3f} px); the previous estimate is kept",
          o.sequence, round + 2, again->refined_spread_px.x(), again->estimate_spread_px.x(),
          again->refined_spread_px.y(), again->estimate_spread_px.y());
    }
    r = again->refinement;
    obs = std::move(again->observations);
  }
  return true;
}

// --profile-offset-ms: the cost with the offset held at the result +- the half width.
void print_offset_profile(const Options& o, const calib::SequenceObservations& obs,
                          const calib::Refinement& r) {
  if (!(o.profile_half_width_ms > 0.0 && o.profile_step_ms > 0.0)) return;
  calib::RefinementConfig fixed = o.refinement;
  fixed.max_offset_step_ns = 0;
  for (double d = -o.profile_half_width_ms; d <= o.profile_half_width_ms + 1e-9; d += o.profile_step_ms) {
    const auto at = r.time_offset_ns + static_cast<std::int64_t>(std::llround(d * 1e6));
    auto p =
        calib::refine_waterline(obs.footprints, obs.boxes, obs.calibration, r.radar_to_camera, at, fixed);
    if (p) {
      std::printf("  offset %9.3f ms  cost %.5f  rms u %.3f v %.3f px  inliers %zu\n",
                  static_cast<double>(at) * 1e-6, p->cost, p->rms_u_px, p->rms_v_px, p->inliers);
    }
  }
}

// --jackknife: the refinement with each target left out; warns when the sequence does not determine the
// extrinsic or the translation's spread exceeds --warn-translation-sd-m.
void print_jackknife(const Options& o, const calib::SequenceObservations& obs, const calib::Refinement& r) {
  auto j = calib::jackknife_by_target(obs.footprints, obs.boxes, obs.calibration, r, o.refinement);
  if (!j) {
    std::printf("uncertainty: not estimated: %s\n", j.status().message().c_str());
    usvt::log::get().warn("{}: the sequence does not determine the extrinsic: {}", o.sequence,
                          j.status().message());
    return;
  }
  const Eigen::Vector3d& t = j->translation_sd_m;
  const Eigen::Vector3d& a = j->rotation_sd_deg;
  std::printf(
      "uncertainty (jackknife over %zu targets, %zu solved): translation sd %.4f %.4f %.4f m (norm "
      "%.4f), rotation sd %.4f %.4f %.4f deg, offset sd %.3f ms; leaving out instance %d moves the "
      "translation %.4f m\n",
      j->targets, j->solved, t.x(), t.y(), t.z(), t.norm(), a.x(), a.y(), a.z(), j->offset_sd_ms,
      j->most_influential_instance, j->most_influential_shift_m);
  for (const auto& d : j->influence) {
    std::printf(
        "  without instance %d (%zu boxes): translation %+.4f %+.4f %+.4f m, rotation %.4f deg, "
        "offset %+.3f ms\n",
        d.instance, d.boxes, d.translation_shift_m.x(), d.translation_shift_m.y(), d.translation_shift_m.z(),
        d.rotation_shift_deg.norm(), d.offset_shift_ms);
  }
  if (t.norm() > o.warn_translation_sd_m) {
    usvt::log::get().warn(
        "{}: translation uncertain: jackknife sd {:.3f} m over {} targets (above {:.3f} m); drive past "
        "near targets on both sides",
        o.sequence, t.norm(), j->targets, o.warn_translation_sd_m);
  }
}

// Stage 2 (--method waterline): the joint waterline refinement from stage 1's estimate, the reassociation
// rounds, the offset profile and the jackknife. Fills `result`; may replace `obs` (reassociation).
[[nodiscard]] bool refine(const Options& o, const calib::Estimate& est, calib::SequenceObservations& obs,
                          Result& result) {
  std::printf("stage 1 (PnP, centroid - box centre): offset %.3f ms, rms %.3f px over %zu inliers of %zu\n",
              static_cast<double>(est.time_offset_ns) * 1e-6, est.rms_reprojection_px, est.inliers,
              est.correspondences);
  const std::size_t targets = calib::count_targets(obs.footprints, obs.boxes);
  if (targets < o.min_targets) {
    usvt::log::get().error(
        "{}: {} target(s) with both boxes and radar returns, need {} (--min-targets): with so few the "
        "extrinsic is not determined",
        o.sequence, targets, o.min_targets);
    return false;
  }
  auto r = calib::refine_waterline(obs.footprints, obs.boxes, obs.calibration, est.radar_to_camera,
                                   est.time_offset_ns, o.refinement);
  if (!r) {
    usvt::log::get().error("{}", r.status().to_string());
    return false;
  }
  if (!reassociate(o, obs, *r)) return false;
  result.refined = *r;
  print_offset_profile(o, obs, *r);
  result.radar_to_camera = r->radar_to_camera;
  result.time_offset_ns = r->time_offset_ns;
  if (o.jackknife) print_jackknife(o, obs, *r);
  return true;
}

void print_result(const Options& o, const calib::Estimate& est, const Result& result) {
  if (o.print_curve) {
    for (const auto& e : est.offset_curve) {
      std::printf("  offset %8.3f ms  cost %10.4f px^2  pairs %zu\n", static_cast<double>(e.offset_ns) * 1e-6,
                  e.cost_px2, e.correspondences);
    }
  }
  std::printf("time offset: %.3f ms (radar stamp + offset = camera stamp)\n",
              static_cast<double>(result.time_offset_ns) * 1e-6);
  std::printf("radar_to_camera:\n");
  const auto& m = result.radar_to_camera;
  for (int r = 0; r < 4; ++r) {
    std::printf("  %10.6f %10.6f %10.6f %10.6f\n", m[static_cast<std::size_t>(r * 4)],
                m[static_cast<std::size_t>(r * 4 + 1)], m[static_cast<std::size_t>(r * 4 + 2)],
                m[static_cast<std::size_t>(r * 4 + 3)]);
  }
  if (result.refined) {
    const calib::Refinement& f = *result.refined;
    std::printf(
        "reprojection: rms %.3f px (box centre column), %.3f px (box bottom row) over %zu inliers of "
        "%zu boxes, %d iterations\n",
        f.rms_u_px, f.rms_v_px, f.inliers, f.boxes, f.iterations);
  } else {
    std::printf("reprojection: rms %.3f px over %zu inliers of %zu pairs, median %.3f px over all\n",
                est.rms_reprojection_px, est.inliers, est.correspondences, est.median_reprojection_px);
  }
}

// --residuals: each box's waterline residual at the true extrinsic and offset, as CSV.
[[nodiscard]] bool write_residuals(const Options& o, const calib::SequenceObservations& obs,
                                   const usvt::Calibration& truth, double true_offset_ns) {
  const auto res =
      calib::waterline_residuals(obs.footprints, obs.boxes, obs.calibration, truth.radar_to_camera,
                                 static_cast<std::int64_t>(std::llround(true_offset_ns)), o.refinement);
  if (!res) {
    usvt::log::get().error("{}", res.status().to_string());
    return false;
  }
  std::FILE* f = std::fopen(o.residuals_path.c_str(), "w");
  if (f == nullptr) {
    usvt::log::get().error("{}: cannot open for writing", o.residuals_path);
    return false;
  }
  std::fprintf(f, "stamp_ns,instance,box_width_px,residual_u_px,residual_v_px,depth_m,bearing_deg,points\n");
  for (const auto& r : *res) {
    const auto& b = obs.boxes[r.box];
    std::fprintf(f, "%lld,%d,%.2f,%.4f,%.4f,%.3f,%.3f,%zu\n", static_cast<long long>(b.stamp_ns), b.instance,
                 b.box.width, r.residual_px.x(), r.residual_px.y(), r.depth_m,
                 r.bearing_rad * 180.0 / usvt::geometry::kPi, r.points);
  }
  std::fclose(f);
  std::printf("residuals at the truth: %zu boxes written to %s\n", res->size(), o.residuals_path.c_str());
  return true;
}

// --truth: stage 1's and the result's errors against the reference calibration, and --residuals.
[[nodiscard]] bool compare_with_truth(const Options& o, const calib::Estimate& est,
                                      const calib::SequenceObservations& obs, const Result& result) {
  auto truth = read_calibration_file(o.truth_path);
  if (!truth) {
    usvt::log::get().error("{}", truth.status().to_string());
    return false;
  }
  const double true_offset_ns = std::isnan(o.truth_offset_ms)
                                    ? static_cast<double>(truth->radar_time_offset_ns)
                                    : o.truth_offset_ms * 1e6;
  if (result.refined) {
    const auto [angle1_deg, distance1_m] =
        calib::extrinsic_difference(est.radar_to_camera, truth->radar_to_camera);
    std::printf("stage 1 against %s: rotation %.4f deg, translation %.4f m, offset error %.3f ms\n",
                o.truth_path.c_str(), angle1_deg, distance1_m,
                (static_cast<double>(est.time_offset_ns) - true_offset_ns) * 1e-6);
  }
  if (!o.residuals_path.empty() && !write_residuals(o, obs, *truth, true_offset_ns)) return false;
  const auto& m = result.radar_to_camera;
  const auto [angle_deg, distance_m] = calib::extrinsic_difference(m, truth->radar_to_camera);
  std::printf("against %s: rotation %.4f deg, translation %.4f m, offset error %.3f ms\n",
              o.truth_path.c_str(), angle_deg, distance_m,
              (static_cast<double>(result.time_offset_ns) - true_offset_ns) * 1e-6);
  std::printf("translation error (camera x right, y down, z forward): %.4f %.4f %.4f m\n",
              m[3] - truth->radar_to_camera[3], m[7] - truth->radar_to_camera[7],
              m[11] - truth->radar_to_camera[11]);
  return true;
}

// --out: the sequence's calibration with the estimated extrinsic and offset, in the YAML form.
[[nodiscard]] bool write_result(const Options& o, const calib::SequenceObservations& obs,
                                const Result& result) {
  usvt::Calibration out = obs.calibration;
  out.radar_to_camera = result.radar_to_camera;
  out.radar_time_offset_ns = result.time_offset_ns;
  const usvt::Status s = usvt::dataset::write_calibration_yaml(o.out_path, out);
  if (!s.is_ok()) {
    usvt::log::get().error("{}", s.to_string());
    return false;
  }
  std::printf("written %s\n", o.out_path.c_str());
  return true;
}

// Everything after the command line: observations, stage 1, stage 2, the report and the files.
[[nodiscard]] bool run(Options& o) {
  if (!resolve_options(o)) return false;
  auto obs = calib::read_sequence_observations(o.root, o.sequence, o.obs);
  if (!obs) {
    usvt::log::get().error("{}", obs.status().to_string());
    return false;
  }
  print_observations(o, *obs);
  if (!o.write_boxes_path.empty() && !write_boxes(o.write_boxes_path, *obs)) return false;
  auto est = calib::estimate(obs->radar, obs->image, obs->calibration, o.estimation);
  if (!est) {
    usvt::log::get().error("{}", est.status().to_string());
    return false;
  }
  Result result{est->radar_to_camera, est->time_offset_ns, std::nullopt};
  if (o.method == "waterline" && !refine(o, *est, *obs, result)) return false;
  print_result(o, *est, result);
  if (!o.truth_path.empty() && !compare_with_truth(o, *est, *obs, result)) return false;
  return o.out_path.empty() || write_result(o, *obs, result);
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-calib")) return 0;
  CLI::App app{"usvt-calib: radar-to-camera extrinsic and time offset from a sequence"};
  Options options;
  add_options(app, options);
  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-calib", options.log_level);
  return run(options) ? 0 : usvt::runtime::kExitFailure;
}
