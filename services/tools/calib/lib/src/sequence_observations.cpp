#include "usvt/calib/sequence_observations.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "median.hpp"
#include "usvt/calib/detection_tracks.hpp"
#include "usvt/cluster/dbscan.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/geometry/camera_model.hpp"

namespace usvt::calib {
namespace {

struct FrameBox {
  int id = -1;
  int class_id = -1;  // 0-based, -1 unknown
  BoxTlwh box;
};

// A box of the chosen source; `observation`: also used as an image observation, not only to associate.
struct SourceBox {
  std::uint32_t frame = 0;
  FrameBox box;
  bool observation = true;
};

using IdPairCounts = std::map<std::pair<int, int>, std::size_t>;  // (box id, column id) -> points

// Gives the points of each cluster that one box of the frame holds the id of that box; every other point gets
// no instance (also the clusters whose box is an untracked detection, id -1). `column_pairs`: when not null
// (boxes other than the gt), the associated points' (box id, column id) pairs are counted there instead of
// being compared one to one.
void associate_scan(std::vector<RadarPoint>& points, const std::vector<FrameBox>& boxes,
                    const geometry::CameraModel& model, const ObservationOptions& options,
                    SequenceObservations& out, IdPairCounts* column_pairs) {
  const bool labelled = std::any_of(points.begin(), points.end(),
                                    [](const RadarPoint& p) { return (p.flags & kPointHasLabel) != 0; });
  // The file's own instances, if it has them, check the association (counted, not used).
  std::vector<std::int32_t> file_instance(points.size(), -1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if ((points[i].flags & kPointHasInstance) != 0) file_instance[i] = points[i].instance;
  }
  std::vector<std::size_t> candidates;
  cluster::FeatureMatrix features;
  features.dims = 3;
  for (std::size_t i = 0; i < points.size(); ++i) {
    RadarPoint& p = points[i];
    p.instance = -1;
    p.flags &= static_cast<std::uint32_t>(~kPointHasInstance);
    if (labelled && ((p.flags & kPointHasLabel) == 0 || p.label < 0)) continue;
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) continue;
    candidates.push_back(i);
    features.values.insert(features.values.end(), {p.x_m, p.y_m, p.z_m});
  }
  if (candidates.empty() || boxes.empty()) return;
  const cluster::DbscanResult clusters =
      cluster::dbscan(features, {options.association_eps_m, options.association_min_samples});
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(clusters.num_clusters));
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (clusters.labels[k] >= 0)
      members[static_cast<std::size_t>(clusters.labels[k])].push_back(candidates[k]);
  }
  const double gate = options.association_gate_px;
  std::vector<std::size_t> inside(boxes.size());
  for (const auto& cluster_points : members) {
    std::fill(inside.begin(), inside.end(), 0);
    // The cluster's class (majority of its points' labels): only boxes of that class can hold it.
    std::map<int, std::size_t> votes;
    for (std::size_t i : cluster_points) {
      if ((points[i].flags & kPointHasLabel) != 0 && points[i].label >= 0) ++votes[points[i].label];
    }
    int cluster_class = -1;
    std::size_t most = 0;
    for (const auto& [label, count] : votes) {
      if (count > most) {
        most = count;
        cluster_class = label;
      }
    }
    for (std::size_t i : cluster_points) {
      const geometry::Projection q = model.project_radar_point({points[i].x_m, points[i].y_m, points[i].z_m});
      if (q.behind_camera) continue;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        if (cluster_class >= 0 && boxes[b].class_id >= 0 && boxes[b].class_id != cluster_class) continue;
        const BoxTlwh& box = boxes[b].box;
        if (q.u_px >= box.left - gate && q.u_px <= box.right() + gate && q.v_px >= box.top - gate &&
            q.v_px <= box.bottom() + gate) {
          ++inside[b];
        }
      }
    }
    // The boxes holding at least half of the points are candidates; among them the one whose bottom row is
    // nearest the cluster's water line (its points moved down by comp_height, lowest image row) wins: a
    // target hidden behind a nearer one has its box inside the nearer one's, but its bottom higher.
    double water_row = -std::numeric_limits<double>::infinity();
    for (std::size_t i : cluster_points) {
      const RadarPoint& p = points[i];
      if ((p.flags & kPointHasCompHeight) == 0 || !std::isfinite(p.comp_height_m)) continue;
      const geometry::Projection q = model.project_radar_point({p.x_m, p.y_m, p.z_m - p.comp_height_m});
      if (!q.behind_camera) water_row = std::max(water_row, q.v_px);
    }
    std::size_t best = 0, candidates_count = 0, best_box = 0;
    double best_gap = std::numeric_limits<double>::infinity(), second_gap = best_gap;
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      if (static_cast<double>(inside[b]) <
          options.association_min_fraction * static_cast<double>(cluster_points.size()))
        continue;
      ++candidates_count;
      const double gap = std::isfinite(water_row) ? std::abs(boxes[b].box.bottom() - water_row) : 0.0;
      if (gap < best_gap) {
        second_gap = best_gap;
        best_gap = gap;
        best_box = b;
        best = inside[b];
      } else if (gap < second_gap) {
        second_gap = gap;
      }
    }
    const std::size_t second =
        candidates_count > 1 && second_gap - best_gap < options.association_row_margin_px ? best : 0;
    if (best == 0) {
      ++out.clusters_without_box;
    } else if (2 * second > best) {
      ++out.clusters_ambiguous;
    } else if (boxes[best_box].id < 0) {
      ++out.clusters_on_untracked_boxes;
    } else {
      ++out.clusters_associated;
      for (std::size_t i : cluster_points) {
        points[i].instance = boxes[best_box].id;
        points[i].flags |= kPointHasInstance;
        if (column_pairs != nullptr) {
          if (file_instance[i] >= 0) ++(*column_pairs)[{points[i].instance, file_instance[i]}];
          continue;
        }
        if (file_instance[i] >= 0 && file_instance[i] != points[i].instance)
          ++out.points_association_disagrees;
        if (file_instance[i] >= 0 && file_instance[i] == points[i].instance) ++out.points_association_agrees;
      }
    }
  }
}

// The boxes of the chosen source, with ids.
Expected<std::vector<SourceBox>> read_boxes(const dataset::SequencePaths& paths, const dataset::SeqInfo& info,
                                            const ObservationOptions& options, dataset::ParseReport& report,
                                            SequenceObservations& out) {
  std::vector<SourceBox> boxes;
  switch (options.box_source) {
    case BoxSource::kGroundTruth: {
      auto gt = dataset::read_gt(paths.gt, dataset::ClassNumbering::kAuto, &report);
      if (!gt) return gt.status();
      for (const auto& row : gt->rows) {
        if (!row.active) continue;
        boxes.push_back(
            {row.frame, {row.id, row.class_id, row.box}, row.visibility >= options.min_visibility});
      }
      break;
    }
    case BoxSource::kTracks: {
      if (options.tracks_path.empty())
        return error(StatusCode::kInvalidArgument, "box source tracks: no tracks file given");
      auto tracks = dataset::read_tracks(options.tracks_path, dataset::ClassNumbering::kAuto, &report);
      if (!tracks) return tracks.status();
      for (const auto& row : tracks->rows) {
        if (row.id < 0) continue;
        boxes.push_back({row.frame, {row.id, row.class_id, row.box}, row.score >= options.min_box_score});
      }
      if (boxes.empty()) {
        return error(
            StatusCode::kInvalidArgument,
            options.tracks_path + ": no rows with a track id (a det.txt has id -1: use the det boxes)");
      }
      break;
    }
    case BoxSource::kDetections: {
      auto det = dataset::read_det(paths.det, &report);
      if (!det) return det.status();
      std::uint32_t last = info.seq_length;
      for (const auto& row : det->rows)
        last = std::max(last, row.frame);
      std::vector<std::vector<Detection>> per_frame(last);
      for (const auto& row : det->rows)
        per_frame[row.frame - 1].push_back({row.box, row.class_id, row.confidence});
      if (det->rows.empty()) return error(StatusCode::kNotFound, paths.det + ": no detections");
      out.detections_read = det->rows.size();
      DetectionTrackingConfig config;
      config.frame_rate_hz = info.frame_rate_hz > 0.0 ? info.frame_rate_hz : 30.0;
      auto tracked = track_detections(per_frame, config);
      if (!tracked) return tracked.status();
      // Detections no track took stay in the association, so that a cluster they hold is not given to a
      // tracked neighbour.
      for (const TrackedBox& t : *tracked) {
        if (t.id >= 0) ++out.tracked_boxes;
        boxes.push_back({t.frame, {t.id, t.class_id, t.box}, t.id >= 0 && t.score >= options.min_box_score});
      }
      break;
    }
  }
  return boxes;
}

}  // namespace

Expected<SequenceObservations> read_sequence_observations(const std::string& dataset_root,
                                                          const std::string& sequence,
                                                          const ObservationOptions& options) {
  auto data = dataset::Dataset::open(dataset_root);
  if (!data) return data.status();
  auto paths = data->sequence(sequence);
  if (!paths) return paths.status();
  auto info = dataset::read_seqinfo(paths->seqinfo);
  if (!info) return info.status();
  dataset::ParseReport report;
  auto stamps = dataset::camera_timestamps(*paths, *info, 0, &report);
  if (!stamps) return stamps.status();
  auto calib = dataset::load_calibration(*paths, *info);
  if (!calib) return calib.status();
  const bool gt_boxes = options.box_source == BoxSource::kGroundTruth;
  if (!gt_boxes && options.instance_source == InstanceSource::kRadarColumn) {
    return error(StatusCode::kInvalidArgument,
                 "instances from the radar column need the gt boxes: the column's ids are the gt's, not the "
                 "tracks'");
  }
  SequenceObservations out;
  auto boxes = read_boxes(*paths, *info, options, report, out);
  if (!boxes) return boxes.status();

  out.calibration = *calib;
  if (!(options.association_eps_m > 0.0) || options.association_min_samples < 1 ||
      !(options.association_gate_px >= 0.0) || !(options.association_min_fraction > 0.0) ||
      options.association_min_fraction > 1.0 || !(options.association_row_margin_px >= 0.0)) {
    return error(StatusCode::kInvalidArgument,
                 "association options: need eps > 0, min_samples >= 1, gate >= 0, min_fraction in (0, 1], "
                 "row_margin >= 0");
  }
  Calibration prior = *calib;
  if (!options.association_prior.empty()) {
    if (options.association_prior.size() != 16) {
      return error(StatusCode::kInvalidArgument, "association prior: need 16 values (row-major 4x4), got " +
                                                     std::to_string(options.association_prior.size()));
    }
    std::copy(options.association_prior.begin(), options.association_prior.end(),
              prior.radar_to_camera.begin());
  }
  // Built at the first scan that needs the association: the instance column alone does not need it.
  std::optional<geometry::CameraModel> prior_model;
  std::map<std::uint32_t, std::vector<FrameBox>> boxes_by_frame;
  for (const SourceBox& b : *boxes) {
    if (b.frame >= 1) boxes_by_frame[b.frame].push_back(b.box);
  }
  static const std::vector<FrameBox> kNoBoxes;
  const double width =
      static_cast<double>(calib->image_width_px != 0 ? calib->image_width_px : info->im_width_px);
  const double height =
      static_cast<double>(calib->image_height_px != 0 ? calib->image_height_px : info->im_height_px);
  for (const SourceBox& row : *boxes) {
    if (!row.observation || row.frame < 1 || row.frame > stamps->size()) continue;
    const BoxTlwh& b = row.box.box;
    const double mx = options.border_margin_px + options.border_margin_frac * b.width;
    const double my = options.border_margin_px + options.border_margin_frac * b.height;
    if (b.left < mx || b.top < my || b.right() > width - mx || b.bottom() > height - my) {
      continue;
    }
    ImageObservation obs;
    obs.stamp_ns = (*stamps)[row.frame - 1];
    obs.instance = row.box.id;
    obs.center_px = {b.center_x(), options.anchor == Anchor::kWaterline ? b.bottom() : b.center_y()};
    out.image.push_back(obs);
    out.boxes.push_back({obs.stamp_ns, row.box.id, b});
    out.box_frames.push_back(row.frame);
  }
  IdPairCounts column_pairs;
  // Each instance's footprints in scan order, kept until every scan is read (a multi-scan footprint needs
  // the neighbouring scans), and the (instance, index) of each in reading order.
  std::map<int, std::vector<ScanFootprint>> by_instance;
  std::vector<std::pair<int, std::size_t>> reading_order;

  for (const std::uint32_t frame : dataset::radar_frames(*paths)) {
    auto scan = dataset::read_radar_csv(paths->radar(frame), {}, &report);
    if (!scan) {
      log::get().warn("usvt-calib: {}", scan.status().to_string());
      continue;
    }
    ++out.radar_scans;
    const bool has_instance_column =
        std::any_of(scan->points.begin(), scan->points.end(),
                    [](const RadarPoint& p) { return (p.flags & kPointHasInstance) != 0; });
    if (options.instance_source == InstanceSource::kBoxAssociation ||
        (options.instance_source == InstanceSource::kAuto && (!gt_boxes || !has_instance_column))) {
      if (!prior_model) {
        auto model = geometry::CameraModel::from_calibration(prior);
        if (!model) return model.status();
        prior_model = std::move(*model);
      }
      out.instances_from_association = true;
      const auto it = boxes_by_frame.find(frame);
      associate_scan(scan->points, it != boxes_by_frame.end() ? it->second : kNoBoxes, *prior_model, options,
                     out, gt_boxes ? nullptr : &column_pairs);
    }
    std::int64_t stamp = scan->stamp_ns;
    if (stamp == 0 && frame >= 1 && frame <= stamps->size()) stamp = (*stamps)[frame - 1];
    std::map<int, std::pair<Eigen::Vector3d, int>> sums;
    std::map<int, std::vector<double>> heights;
    std::map<int, std::vector<Eigen::Vector3d>> instance_points;
    std::vector<Eigen::Vector3d> plane_points;
    std::vector<double> plane_heights;
    for (const RadarPoint& p : scan->points) {
      const Eigen::Vector3d xyz(p.x_m, p.y_m, p.z_m);
      if ((p.flags & kPointHasCompHeight) == 0 || !xyz.allFinite() || !std::isfinite(p.comp_height_m))
        continue;
      plane_points.push_back(xyz);
      plane_heights.push_back(p.comp_height_m);
    }
    const auto plane = fit_water_plane(plane_points, plane_heights);
    if (!plane) ++out.scans_without_water_plane;
    for (const RadarPoint& p : scan->points) {
      if ((p.flags & kPointHasInstance) == 0 || p.instance < 0) {
        ++out.points_without_instance;
        continue;
      }
      auto& [sum, count] = sums.try_emplace(p.instance, Eigen::Vector3d::Zero(), 0).first->second;
      sum += Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
      ++count;
      heights[p.instance].push_back(p.z_m);
      if (plane) instance_points[p.instance].push_back(drop_to_water(*plane, {p.x_m, p.y_m, p.z_m}));
    }
    for (auto& [instance, points] : instance_points) {
      if (points.size() < static_cast<std::size_t>(std::max(options.min_points, 1))) continue;
      auto& scans = by_instance[instance];
      reading_order.emplace_back(instance, scans.size());
      scans.push_back({stamp, *plane, std::move(points)});
    }
    for (const auto& [instance, sum_count] : sums) {
      if (sum_count.second < options.min_points) continue;
      RadarObservation obs;
      obs.stamp_ns = stamp;
      obs.instance = instance;
      obs.centroid_m = sum_count.first / static_cast<double>(sum_count.second);
      if (options.anchor == Anchor::kWaterline) {
        auto& z = heights[instance];
        const auto k =
            static_cast<std::size_t>(options.waterline_percentile * static_cast<double>(z.size() - 1));
        std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(k), z.end());
        obs.centroid_m.z() = z[k];
      }
      obs.points = sum_count.second;
      out.radar.push_back(obs);
    }
  }
  const auto half_window_ns = static_cast<std::int64_t>(std::llround(options.footprint_window_ms * 1e6));
  for (const auto& [instance, k] : reading_order) {
    const std::vector<ScanFootprint>& scans = by_instance[instance];
    const ScanFootprint& entry = scans[k];
    std::vector<Eigen::Vector3d> points = entry.points_m;
    std::vector<Eigen::Vector3d> bottom_points =
        half_window_ns > 0 ? accumulate_footprint(scans, k, half_window_ns) : points;
    if (options.footprint_window_columns && half_window_ns > 0) points = bottom_points;
    if (options.footprint_scale != 1.0) {
      for (auto* set : {&points, &bottom_points}) {
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (const auto& q : *set)
          centre += q;
        centre /= static_cast<double>(set->size());
        for (auto& q : *set)
          q = centre + options.footprint_scale * (q - centre);
      }
    }
    RadarFootprint fp{entry.stamp_ns, instance, {}, {}, entry.points_m.size()};
    if (options.waterline_from_rectangle || options.waterline_scale != 1.0) {
      const FootprintRectangle rect =
          fit_footprint_rectangle(entry.plane, bottom_points, options.waterline_from_rectangle,
                                  options.single_face_m, options.rectangle_criterion);
      if (options.waterline_from_rectangle) {
        const auto c = rect.corners(options.waterline_scale);
        fp.waterline_m.assign(c.begin(), c.end());
      } else {
        for (const auto& q : bottom_points)
          fp.waterline_m.push_back(rect.centre + options.waterline_scale * (q - rect.centre));
      }
    } else if (half_window_ns > 0 && !options.footprint_window_columns) {
      fp.waterline_m = std::move(bottom_points);
    }
    fp.points_m = std::move(points);
    out.footprints.push_back(std::move(fp));
  }
  // Boxes other than the gt: a point agrees with the column when its column id is its box id's majority.
  std::map<int, std::pair<std::size_t, std::size_t>> per_box_id;  // id -> (points, of the majority column id)
  for (const auto& [ids, count] : column_pairs) {
    auto& [total, most] = per_box_id[ids.first];
    total += count;
    most = std::max(most, count);
  }
  for (const auto& [id, counts] : per_box_id) {
    out.points_association_agrees += counts.second;
    out.points_association_disagrees += counts.first - counts.second;
  }
  if (report.bad_rows() > 0) log::get().warn("usvt-calib: {}", report.summary());
  return out;
}

// A new association with a better estimate should not spread the residuals; this much more is a diverged
// solve.
constexpr double kMaxSpreadGrowth = 1.5;

Expected<Reassociation> reassociate_and_refine(const std::string& dataset_root, const std::string& sequence,
                                               const ObservationOptions& options, const Refinement& estimate,
                                               const RefinementConfig& config) {
  ObservationOptions again = options;
  again.association_prior.assign(estimate.radar_to_camera.begin(), estimate.radar_to_camera.end());
  auto obs = read_sequence_observations(dataset_root, sequence, again);
  if (!obs) return obs.status();
  auto refined = refine_waterline(obs->footprints, obs->boxes, obs->calibration, estimate.radar_to_camera,
                                  estimate.time_offset_ns, config);
  if (!refined) return refined.status();
  auto before = waterline_residuals(obs->footprints, obs->boxes, obs->calibration, estimate.radar_to_camera,
                                    estimate.time_offset_ns, config);
  auto after = waterline_residuals(obs->footprints, obs->boxes, obs->calibration, refined->radar_to_camera,
                                   refined->time_offset_ns, config);
  if (!before) return before.status();
  if (!after) return after.status();
  // The median absolute residual per axis (column, row) of each.
  const auto spread = [](const std::vector<BoxResidual>& residuals) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double> magnitudes;
      for (const auto& r : residuals)
        magnitudes.push_back(std::abs(r.residual_px(axis)));
      if (magnitudes.empty())
        return Eigen::Vector2d(std::numeric_limits<double>::infinity(),
                               std::numeric_limits<double>::infinity());
      m(axis) = upper_median(std::move(magnitudes));
    }
    return m;
  };
  Reassociation out{std::move(*obs), *refined, false, spread(*before), spread(*after)};
  const Eigen::Vector2d limit =
      kMaxSpreadGrowth * out.estimate_spread_px.cwiseMax(Eigen::Vector2d::Constant(0.05));
  if (out.refined_spread_px.x() > limit.x() || out.refined_spread_px.y() > limit.y()) {
    out.kept_estimate = true;
    out.refinement = estimate;
  }
  return out;
}

}  // namespace usvt::calib
