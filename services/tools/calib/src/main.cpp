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

usvt::Expected<usvt::Calibration> read_calibration_file(const std::string& path) {
  return path.size() > 4 && path.substr(path.size() - 4) == ".txt"
             ? usvt::dataset::read_calibration_txt(path)
             : usvt::dataset::read_calibration_yaml(path);
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-calib")) return 0;
  CLI::App app{"usvt-calib: radar-to-camera extrinsic and time offset from a sequence"};
  std::string root, sequence, out_path, truth_path, log_level = "info";
  usvt::calib::ObservationOptions obs_options;
  obs_options.waterline_scale = 0.9;            // the simulator's hulls (docs/calibration.md)
  obs_options.waterline_from_rectangle = true;  // the best of the variants measured there
  usvt::calib::EstimationConfig config;
  double offset_min_ms = -200.0, offset_max_ms = 200.0;
  double coarse_step_ms = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--dataset", root, "dataset root")->required();
  app.add_option("--seq", sequence, "sequence name")->required();
  app.add_option("--out", out_path, "write the estimated calibration (YAML form) here");
  app.add_option("--truth", truth_path, "reference calibration (YAML or .txt) to compare with");
  app.add_option("--offset-min-ms", offset_min_ms, "time offset search start [ms]");
  app.add_option("--offset-max-ms", offset_max_ms, "time offset search end [ms]");
  app.add_option(
      "--coarse-step-ms", coarse_step_ms,
      "stage 1 offset grid step [ms] (default 20 with --method waterline, which searches again, else 5)");
  app.add_option("--inlier-px", config.inlier_threshold_px,
                 "RANSAC inlier threshold and cost truncation [px]");
  app.add_option("--min-points", obs_options.min_points, "radar points per instance and scan");
  app.add_option("--min-visibility", obs_options.min_visibility, "ground-truth visibility threshold");
  app.add_option("--footprint-scale", obs_options.footprint_scale,
                 "waterline: shrink each radar footprint about its centroid by this (hull flare)");
  app.add_option("--waterline-scale", obs_options.waterline_scale,
                 "waterline: box-bottom points = footprint shrunk by this about its rectangle centre (hull "
                 "flare; 1: wall-sided)");
  app.add_flag("--waterline-rectangle,!--no-waterline-rectangle", obs_options.waterline_from_rectangle,
               "waterline: box-bottom points = corners of the footprint's face-fitted rectangle (default; "
               "--no-waterline-rectangle: the footprint's returns)");
  std::string boxes = "gt";
  app.add_option("--boxes", boxes,
                 "image boxes: gt (gt/gt.txt), det (det/det.txt linked into tracks by a camera-only "
                 "ByteTrack) or tracks (--tracks FILE, a MOT results file with track ids)")
      ->check(CLI::IsMember({"gt", "det", "tracks"}));
  app.add_option("--tracks", obs_options.tracks_path,
                 "MOT results file (frame,id,left,top,width,height,score,class,...) for --boxes tracks");
  app.add_option("--min-box-score", obs_options.min_box_score,
                 "--boxes det|tracks: boxes scored lower are only used to associate, not as observations");
  double border_margin_frac = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--border-margin-frac", border_margin_frac,
                 "boxes nearer the image border than 2 px + this x their size are skipped (default 0.15 with "
                 "--boxes det|tracks, whose boxes of cut targets can end short of the border, else 0)");
  int reassociate_rounds = 1;
  app.add_option("--reassociate", reassociate_rounds,
                 "waterline, instances by association: associate again this many times with the estimate as "
                 "the prior, each followed by the refinement (0: none)");
  std::string write_boxes_path;
  app.add_option("--write-boxes", write_boxes_path,
                 "write the boxes used as observations, with their ids, as MOT result rows here (readable "
                 "by --tracks)");
  std::string instances = "auto";
  app.add_option(
         "--instances", instances,
         "radar point instances: auto (the radar files' instance column with gt boxes, else associate), "
         "radar (the column only, gt boxes only) or associate (clusters matched to the boxes of their "
         "frame)")
      ->check(CLI::IsMember({"auto", "radar", "associate"}));
  std::string association_prior_path;
  app.add_option("--association-prior", association_prior_path,
                 "calibration file (YAML or .txt) whose extrinsic projects the clusters for the association "
                 "(default: the sequence's own)");
  app.add_option("--association-min-fraction", obs_options.association_min_fraction,
                 "association: share of a cluster's points a box must hold");
  app.add_option("--association-row-margin-px", obs_options.association_row_margin_px,
                 "association: the nearest box bottom must beat the next by this [px]");
  app.add_option("--association-eps-m", obs_options.association_eps_m, "association: DBSCAN radius [m]");
  app.add_option("--association-gate-px", obs_options.association_gate_px,
                 "association: a box grown by this holds a cluster's projected points [px]");
  app.add_option("--single-face-m", obs_options.single_face_m,
                 "waterline rectangle: an axis thinner than this is one face [m]");
  app.add_option("--footprint-window-ms", obs_options.footprint_window_ms,
                 "waterline rectangle from the instance's returns of the scans within this of each scan, "
                 "moved along its motion (0: one scan) [ms]")
      ->check(CLI::Range(0.0, 2000.0));
  app.add_flag("--footprint-window-columns", obs_options.footprint_window_columns,
               "the box-centre columns from those returns too");
  std::string rectangle_criterion = "area";
  app.add_option("--rectangle-criterion", rectangle_criterion,
                 "waterline rectangle orientation: area (smallest) or edge-variance (L-shape fit)")
      ->check(CLI::IsMember({"area", "edge-variance"}));
  std::string anchor = "centroid";
  app.add_option("--anchor", anchor,
                 "centroid (radar centroid - box centre) or waterline (low radar point - box bottom)")
      ->check(CLI::IsMember({"centroid", "waterline"}));
  double truth_offset_ms = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--truth-offset-ms", truth_offset_ms,
                 "true time offset when --truth's file does not hold it [ms]");
  std::string method = "waterline";
  app.add_option("--method", method, "pnp (stage 1 only) or waterline (stage 1, then the joint refinement)")
      ->check(CLI::IsMember({"pnp", "waterline"}));
  usvt::calib::RefinementConfig refine_config;
  app.add_option("--huber-sigmas", refine_config.huber_sigmas,
                 "waterline refinement: Huber threshold [robust sigmas of the residuals]");
  app.add_option("--outlier-sigmas", refine_config.outlier_sigmas,
                 "waterline refinement: rejection at this many robust sigmas");
  app.add_option("--max-iterations", refine_config.max_iterations,
                 "waterline refinement: LM iterations per round");
  app.add_option("--rounds", refine_config.rounds, "waterline refinement: solve/reject rounds");
  double profile_half_width_ms = 0.0, profile_step_ms = 2.0;
  app.add_option("--profile-offset-ms", profile_half_width_ms,
                 "waterline: also print the cost with the offset held at the result +- this [ms]");
  app.add_option("--profile-step-ms", profile_step_ms, "step of --profile-offset-ms [ms]");
  std::string residuals_path;
  app.add_option("--residuals", residuals_path,
                 "waterline: write each box's residual at --truth's extrinsic and offset (CSV) here");
  bool jackknife = true;
  app.add_flag(
      "--jackknife,!--no-jackknife", jackknife,
      "waterline: repeat the refinement with each target left out and print the spread (default on)");
  double warn_translation_sd_m = 0.1;
  app.add_option("--warn-translation-sd-m", warn_translation_sd_m,
                 "waterline: warn when the jackknife's translation sd exceeds this [m]");
  std::size_t min_targets = 3;
  app.add_option("--min-targets", min_targets,
                 "waterline: refuse sequences with fewer targets (with boxes and radar) than this");
  bool print_curve = false;
  app.add_flag("--print-curve", print_curve, "print the coarse offset search (offset, cost, pairs)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-calib", log_level);
  obs_options.anchor =
      anchor == "waterline" ? usvt::calib::Anchor::kWaterline : usvt::calib::Anchor::kCentroid;
  obs_options.rectangle_criterion = rectangle_criterion == "edge-variance"
                                        ? usvt::calib::RectangleCriterion::kEdgeVariance
                                        : usvt::calib::RectangleCriterion::kMinArea;
  config.offset_min_ns = static_cast<std::int64_t>(offset_min_ms * 1e6);
  config.offset_max_ns = static_cast<std::int64_t>(offset_max_ms * 1e6);
  if (std::isnan(coarse_step_ms)) coarse_step_ms = method == "waterline" ? 20.0 : 5.0;
  config.coarse_step_ns = static_cast<std::int64_t>(coarse_step_ms * 1e6);

  obs_options.box_source = boxes == "det"      ? usvt::calib::BoxSource::kDetections
                           : boxes == "tracks" ? usvt::calib::BoxSource::kTracks
                                               : usvt::calib::BoxSource::kGroundTruth;
  obs_options.border_margin_frac =
      std::isnan(border_margin_frac) ? (boxes == "gt" ? 0.0 : 0.15) : border_margin_frac;
  if (boxes == "tracks" && obs_options.tracks_path.empty()) {
    usvt::log::get().error("--boxes tracks needs --tracks FILE");
    return usvt::runtime::kExitFailure;
  }
  obs_options.instance_source = instances == "radar"       ? usvt::calib::InstanceSource::kRadarColumn
                                : instances == "associate" ? usvt::calib::InstanceSource::kBoxAssociation
                                                           : usvt::calib::InstanceSource::kAuto;
  if (!association_prior_path.empty()) {
    auto prior = read_calibration_file(association_prior_path);
    if (!prior) {
      usvt::log::get().error("{}", prior.status().to_string());
      return usvt::runtime::kExitFailure;
    }
    obs_options.association_prior.assign(prior->radar_to_camera.begin(), prior->radar_to_camera.end());
  }
  auto obs = usvt::calib::read_sequence_observations(root, sequence, obs_options);
  if (!obs) {
    usvt::log::get().error("{}", obs.status().to_string());
    return usvt::runtime::kExitFailure;
  }
  std::printf("sequence %s: %zu radar scans, %zu instance centroids, %zu boxes\n", sequence.c_str(),
              obs->radar_scans, obs->radar.size(), obs->image.size());
  if (obs_options.box_source == usvt::calib::BoxSource::kDetections) {
    std::printf("boxes: %zu detections, %zu of them in tracks (camera-only ByteTrack)\n",
                obs->detections_read, obs->tracked_boxes);
  }
  if (obs->instances_from_association) {
    std::printf(
        "radar instances by association with the %s boxes: %zu clusters matched, %zu without a box, %zu "
        "ambiguous, %zu on untracked detections\n",
        boxes.c_str(), obs->clusters_associated, obs->clusters_without_box, obs->clusters_ambiguous,
        obs->clusters_on_untracked_boxes);
    if (obs->points_association_agrees + obs->points_association_disagrees > 0) {
      std::printf("  against the radar files' instance column: %zu points agree, %zu disagree\n",
                  obs->points_association_agrees, obs->points_association_disagrees);
    }
  }
  if (!write_boxes_path.empty()) {
    std::FILE* f = std::fopen(write_boxes_path.c_str(), "w");
    if (f == nullptr) {
      usvt::log::get().error("{}: cannot open for writing", write_boxes_path);
      return usvt::runtime::kExitFailure;
    }
    for (std::size_t i = 0; i < obs->boxes.size(); ++i) {
      const auto& b = obs->boxes[i];
      std::fprintf(f, "%u,%d,%.2f,%.2f,%.2f,%.2f,1,-1,-1,-1\n", obs->box_frames[i], b.instance, b.box.left,
                   b.box.top, b.box.width, b.box.height);
    }
    std::fclose(f);
  }
  auto est = usvt::calib::estimate(obs->radar, obs->image, obs->calibration, config);
  if (!est) {
    usvt::log::get().error("{}", est.status().to_string());
    return usvt::runtime::kExitFailure;
  }
  std::array<double, 16> radar_to_camera = est->radar_to_camera;
  std::int64_t time_offset_ns = est->time_offset_ns;
  std::optional<usvt::calib::Refinement> refined;
  if (method == "waterline") {
    std::printf("stage 1 (PnP, centroid - box centre): offset %.3f ms, rms %.3f px over %zu inliers of %zu\n",
                static_cast<double>(est->time_offset_ns) * 1e-6, est->rms_reprojection_px, est->inliers,
                est->correspondences);
    const std::size_t targets = usvt::calib::count_targets(obs->footprints, obs->boxes);
    if (targets < min_targets) {
      usvt::log::get().error(
          "{}: {} target(s) with both boxes and radar returns, need {} (--min-targets): with so few the "
          "extrinsic is not determined",
          sequence, targets, min_targets);
      return usvt::runtime::kExitFailure;
    }
    auto r = usvt::calib::refine_waterline(obs->footprints, obs->boxes, obs->calibration,
                                           est->radar_to_camera, est->time_offset_ns, refine_config);
    if (!r) {
      usvt::log::get().error("{}", r.status().to_string());
      return usvt::runtime::kExitFailure;
    }
    // The association again with this estimate instead of the prior, then the refinement from the estimate.
    for (int round = 0; obs->instances_from_association && round < reassociate_rounds; ++round) {
      auto again = usvt::calib::reassociate_and_refine(root, sequence, obs_options, *r, refine_config);
      if (!again) {
        usvt::log::get().error("{}", again.status().to_string());
        return usvt::runtime::kExitFailure;
      }
      const usvt::calib::SequenceObservations& obs2 = again->observations;
      std::printf(
          "association %d, with the estimate: %zu clusters matched, %zu without a box, %zu ambiguous\n",
          round + 2, obs2.clusters_associated, obs2.clusters_without_box, obs2.clusters_ambiguous);
      if (obs2.points_association_agrees + obs2.points_association_disagrees > 0) {
        std::printf("  against the radar files' instance column: %zu points agree, %zu disagree\n",
                    obs2.points_association_agrees, obs2.points_association_disagrees);
      }
      std::printf(
          "  median |residual| (column, row) on these boxes: previous estimate %.3f, %.3f px; refined "
          "again %.3f, %.3f px: %s\n",
          again->estimate_spread_px.x(), again->estimate_spread_px.y(), again->refined_spread_px.x(),
          again->refined_spread_px.y(), again->kept_estimate ? "previous kept" : "refined kept");
      if (again->kept_estimate) {
        usvt::log::get().warn(
            "{}: the refinement after association {} spreads the residuals more than 1.5 times "
            "(column {:.3f} against {:.3f} px, row {:.3f} against {:.3f} px); the previous estimate is kept",
            sequence, round + 2, again->refined_spread_px.x(), again->estimate_spread_px.x(),
            again->refined_spread_px.y(), again->estimate_spread_px.y());
      }
      *r = again->refinement;
      *obs = std::move(again->observations);
    }
    refined = *r;
    if (profile_half_width_ms > 0.0 && profile_step_ms > 0.0) {
      usvt::calib::RefinementConfig fixed = refine_config;
      fixed.max_offset_step_ns = 0;
      for (double d = -profile_half_width_ms; d <= profile_half_width_ms + 1e-9; d += profile_step_ms) {
        const auto at = r->time_offset_ns + static_cast<std::int64_t>(std::llround(d * 1e6));
        auto p = usvt::calib::refine_waterline(obs->footprints, obs->boxes, obs->calibration,
                                               r->radar_to_camera, at, fixed);
        if (p) {
          std::printf("  offset %9.3f ms  cost %.5f  rms u %.3f v %.3f px  inliers %zu\n",
                      static_cast<double>(at) * 1e-6, p->cost, p->rms_u_px, p->rms_v_px, p->inliers);
        }
      }
    }
    radar_to_camera = r->radar_to_camera;
    time_offset_ns = r->time_offset_ns;
    if (jackknife) {
      auto j =
          usvt::calib::jackknife_by_target(obs->footprints, obs->boxes, obs->calibration, *r, refine_config);
      if (!j) {
        std::printf("uncertainty: not estimated: %s\n", j.status().message().c_str());
        usvt::log::get().warn("{}: the sequence does not determine the extrinsic: {}", sequence,
                              j.status().message());
      } else {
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
              d.instance, d.boxes, d.translation_shift_m.x(), d.translation_shift_m.y(),
              d.translation_shift_m.z(), d.rotation_shift_deg.norm(), d.offset_shift_ms);
        }
        if (t.norm() > warn_translation_sd_m) {
          usvt::log::get().warn(
              "{}: translation uncertain: jackknife sd {:.3f} m over {} targets (above {:.3f} m); drive past "
              "near targets on both sides",
              sequence, t.norm(), j->targets, warn_translation_sd_m);
        }
      }
    }
  }
  if (print_curve) {
    for (const auto& e : est->offset_curve) {
      std::printf("  offset %8.3f ms  cost %10.4f px^2  pairs %zu\n", static_cast<double>(e.offset_ns) * 1e-6,
                  e.cost_px2, e.correspondences);
    }
  }
  std::printf("time offset: %.3f ms (radar stamp + offset = camera stamp)\n",
              static_cast<double>(time_offset_ns) * 1e-6);
  std::printf("radar_to_camera:\n");
  for (int r = 0; r < 4; ++r) {
    std::printf("  %10.6f %10.6f %10.6f %10.6f\n", radar_to_camera[static_cast<std::size_t>(r * 4)],
                radar_to_camera[static_cast<std::size_t>(r * 4 + 1)],
                radar_to_camera[static_cast<std::size_t>(r * 4 + 2)],
                radar_to_camera[static_cast<std::size_t>(r * 4 + 3)]);
  }
  if (refined) {
    std::printf(
        "reprojection: rms %.3f px (box centre column), %.3f px (box bottom row) over %zu inliers of "
        "%zu boxes, %d iterations\n",
        refined->rms_u_px, refined->rms_v_px, refined->inliers, refined->boxes, refined->iterations);
  } else {
    std::printf("reprojection: rms %.3f px over %zu inliers of %zu pairs, median %.3f px over all\n",
                est->rms_reprojection_px, est->inliers, est->correspondences, est->median_reprojection_px);
  }

  if (!truth_path.empty()) {
    auto truth = read_calibration_file(truth_path);
    if (!truth) {
      usvt::log::get().error("{}", truth.status().to_string());
      return usvt::runtime::kExitFailure;
    }
    const double true_offset_ns = std::isnan(truth_offset_ms)
                                      ? static_cast<double>(truth->radar_time_offset_ns)
                                      : truth_offset_ms * 1e6;
    if (refined) {
      const auto [angle1_deg, distance1_m] =
          usvt::calib::extrinsic_difference(est->radar_to_camera, truth->radar_to_camera);
      std::printf("stage 1 against %s: rotation %.4f deg, translation %.4f m, offset error %.3f ms\n",
                  truth_path.c_str(), angle1_deg, distance1_m,
                  (static_cast<double>(est->time_offset_ns) - true_offset_ns) * 1e-6);
    }
    if (!residuals_path.empty()) {
      const auto res = usvt::calib::waterline_residuals(
          obs->footprints, obs->boxes, obs->calibration, truth->radar_to_camera,
          static_cast<std::int64_t>(std::llround(true_offset_ns)), refine_config);
      if (!res) {
        usvt::log::get().error("{}", res.status().to_string());
        return usvt::runtime::kExitFailure;
      }
      std::FILE* f = std::fopen(residuals_path.c_str(), "w");
      if (f == nullptr) {
        usvt::log::get().error("{}: cannot open for writing", residuals_path);
        return usvt::runtime::kExitFailure;
      }
      std::fprintf(f,
                   "stamp_ns,instance,box_width_px,residual_u_px,residual_v_px,depth_m,bearing_deg,points\n");
      for (const auto& r : *res) {
        const auto& b = obs->boxes[r.box];
        std::fprintf(f, "%lld,%d,%.2f,%.4f,%.4f,%.3f,%.3f,%zu\n", static_cast<long long>(b.stamp_ns),
                     b.instance, b.box.width, r.residual_px.x(), r.residual_px.y(), r.depth_m,
                     r.bearing_rad * 180.0 / usvt::geometry::kPi, r.points);
      }
      std::fclose(f);
      std::printf("residuals at the truth: %zu boxes written to %s\n", res->size(), residuals_path.c_str());
    }
    const auto [angle_deg, distance_m] =
        usvt::calib::extrinsic_difference(radar_to_camera, truth->radar_to_camera);
    std::printf("against %s: rotation %.4f deg, translation %.4f m, offset error %.3f ms\n",
                truth_path.c_str(), angle_deg, distance_m,
                (static_cast<double>(time_offset_ns) - true_offset_ns) * 1e-6);
    std::printf("translation error (camera x right, y down, z forward): %.4f %.4f %.4f m\n",
                radar_to_camera[3] - truth->radar_to_camera[3],
                radar_to_camera[7] - truth->radar_to_camera[7],
                radar_to_camera[11] - truth->radar_to_camera[11]);
  }
  if (!out_path.empty()) {
    usvt::Calibration out = obs->calibration;
    out.radar_to_camera = radar_to_camera;
    out.radar_time_offset_ns = time_offset_ns;
    const usvt::Status s = usvt::dataset::write_calibration_yaml(out_path, out);
    if (!s.is_ok()) {
      usvt::log::get().error("{}", s.to_string());
      return usvt::runtime::kExitFailure;
    }
    std::printf("written %s\n", out_path.c_str());
  }
  return 0;
}
