#include "usvt/calib/sequence_observations.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"

namespace usvt::calib {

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
  auto gt = dataset::read_gt(paths->gt, dataset::ClassNumbering::kAuto, &report);
  if (!gt) return gt.status();

  SequenceObservations out;
  out.calibration = *calib;
  const double width =
      static_cast<double>(calib->image_width_px != 0 ? calib->image_width_px : info->im_width_px);
  const double height =
      static_cast<double>(calib->image_height_px != 0 ? calib->image_height_px : info->im_height_px);
  for (const auto& row : gt->rows) {
    if (!row.active || row.visibility < options.min_visibility || row.frame < 1 ||
        row.frame > stamps->size()) {
      continue;
    }
    const BoxTlwh& b = row.box;
    if (b.left < options.border_margin_px || b.top < options.border_margin_px ||
        b.right() > width - options.border_margin_px || b.bottom() > height - options.border_margin_px) {
      continue;
    }
    ImageObservation obs;
    obs.stamp_ns = (*stamps)[row.frame - 1];
    obs.instance = row.id;
    obs.center_px = {b.center_x(), options.anchor == Anchor::kWaterline ? b.bottom() : b.center_y()};
    out.image.push_back(obs);
    out.boxes.push_back({obs.stamp_ns, row.id, b});
  }

  for (const std::uint32_t frame : dataset::radar_frames(*paths)) {
    auto scan = dataset::read_radar_csv(paths->radar(frame), {}, &report);
    if (!scan) {
      log::get().warn("usvt-calib: {}", scan.status().to_string());
      continue;
    }
    ++out.radar_scans;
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
      if (options.footprint_scale != 1.0) {
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (const auto& q : points)
          centre += q;
        centre /= static_cast<double>(points.size());
        for (auto& q : points)
          q = centre + options.footprint_scale * (q - centre);
      }
      RadarFootprint fp{stamp, instance, {}, {}, points.size()};
      if (options.waterline_from_rectangle || options.waterline_scale != 1.0) {
        const FootprintRectangle rect =
            fit_footprint_rectangle(*plane, points, options.waterline_from_rectangle, options.single_face_m);
        if (options.waterline_from_rectangle) {
          const auto c = rect.corners(options.waterline_scale);
          fp.waterline_m.assign(c.begin(), c.end());
        } else {
          for (const auto& q : points)
            fp.waterline_m.push_back(rect.centre + options.waterline_scale * (q - rect.centre));
        }
      }
      fp.points_m = std::move(points);
      out.footprints.push_back(std::move(fp));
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
  if (report.bad_rows() > 0) log::get().warn("usvt-calib: {}", report.summary());
  return out;
}

}  // namespace usvt::calib
