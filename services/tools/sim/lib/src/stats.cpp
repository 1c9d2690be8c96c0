#include "usvt/sim/stats.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/viz/radar_uv.hpp"

namespace usvt::sim {

Expected<DatasetStats> compute_stats(const std::string& root, const std::string& split,
                                     dataset::ParseReport* report) {
  auto ds = dataset::Dataset::open(root);
  if (!ds) return ds.status();
  DatasetStats stats;
  std::set<std::pair<std::string, int>> camera_ids[4], radar_ids[4];  // index 3: overall
  for (const dataset::SequencePaths& seq : ds->sequences()) {
    if (!split.empty() && split != dataset::to_string(seq.split)) continue;
    auto info = dataset::read_seqinfo(seq.seqinfo);
    if (!info) return info.status();
    ++stats.sequences;
    (seq.split == dataset::Split::kTrain ? stats.train_sequences : stats.test_sequences) += 1;
    stats.frames += info->seq_length;
    stats.duration_s += info->seq_length / info->frame_rate_hz;
    auto gt = dataset::read_gt(seq.gt, dataset::ClassNumbering::kAuto, report);
    if (!gt) return gt.status();
    std::map<std::uint32_t, std::array<bool, 4>> frames_with;
    for (const auto& row : gt->rows) {
      if (row.class_id < 0 || row.class_id > 2) continue;
      const auto c = static_cast<std::size_t>(row.class_id);
      ++stats.per_class[c].camera_objects;
      ++stats.overall.camera_objects;
      camera_ids[c].insert({seq.name, row.id});
      camera_ids[3].insert({seq.name, row.id});
      auto& flags = frames_with[row.frame];
      flags[c] = true;
      flags[3] = true;
    }
    for (const auto& entry : frames_with) {
      for (std::size_t c = 0; c < 3; ++c)
        stats.per_class[c].camera_frames += entry.second[c] ? 1 : 0;
      stats.overall.camera_frames += entry.second[3] ? 1 : 0;
    }
    for (std::uint32_t frame : dataset::radar_frames(seq)) {
      auto scan = dataset::read_radar_csv(seq.radar(frame), {}, report);
      if (!scan) return scan.status();
      ++stats.radar_scans;
      struct Object {
        int label = -1;
        std::uint64_t points = 0;
        double velocity_sum = 0.0;
      };
      std::map<int, Object> objects;
      for (const RadarPoint& p : scan->points) {
        if (p.label < 0 || p.label > 2 || p.instance < 0) continue;
        auto& o = objects[p.instance];
        o.label = p.label;
        ++o.points;
        o.velocity_sum += p.comp_velocity_mps;
        stats.per_class[static_cast<std::size_t>(p.label)].power_sum_db += p.power_db;
        stats.overall.power_sum_db += p.power_db;
      }
      std::array<bool, 4> seen{};
      for (const auto& entry : objects) {
        const auto c = static_cast<std::size_t>(entry.second.label);
        const double speed = std::abs(entry.second.velocity_sum / static_cast<double>(entry.second.points));
        for (ClassStats* cs : {&stats.per_class[c], &stats.overall}) {
          ++cs->radar_objects;
          cs->radar_points += entry.second.points;
          cs->speed_sum_mps += speed;
        }
        radar_ids[c].insert({seq.name, entry.first});
        radar_ids[3].insert({seq.name, entry.first});
        seen[c] = true;
        seen[3] = true;
      }
      for (std::size_t c = 0; c < 3; ++c)
        stats.per_class[c].radar_frames += seen[c] ? 1 : 0;
      stats.overall.radar_frames += seen[3] ? 1 : 0;
    }
  }
  for (std::size_t c = 0; c < 3; ++c) {
    stats.per_class[c].camera_ids = camera_ids[c].size();
    stats.per_class[c].radar_ids = radar_ids[c].size();
  }
  stats.overall.camera_ids = camera_ids[3].size();
  stats.overall.radar_ids = radar_ids[3].size();
  return stats;
}

std::string format_stats_markdown(const DatasetStats& s) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "%llu sequences (%llu train, %llu test), %.0f s, %llu camera frames, %llu radar scans\n\n",
                static_cast<unsigned long long>(s.sequences),
                static_cast<unsigned long long>(s.train_sequences),
                static_cast<unsigned long long>(s.test_sequences), s.duration_s,
                static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.radar_scans));
  out += line;
  out += "| Modality | Attribute | Overall | Ship | Boat | Vessel |\n|---|---|---:|---:|---:|---:|\n";
  const auto row_u = [&](const char* modality, const char* name, auto getter) {
    std::snprintf(line, sizeof line, "| %s | %s | %llu | %llu | %llu | %llu |\n", modality, name,
                  static_cast<unsigned long long>(getter(s.overall)),
                  static_cast<unsigned long long>(getter(s.per_class[0])),
                  static_cast<unsigned long long>(getter(s.per_class[1])),
                  static_cast<unsigned long long>(getter(s.per_class[2])));
    out += line;
  };
  const auto row_d = [&](const char* name, auto getter) {
    std::snprintf(line, sizeof line, "| Radar | %s | %.2f | %.2f | %.2f | %.2f |\n", name, getter(s.overall),
                  getter(s.per_class[0]), getter(s.per_class[1]), getter(s.per_class[2]));
    out += line;
  };
  row_u("Camera", "Frames", [](const ClassStats& c) { return c.camera_frames; });
  row_u("Camera", "Objects", [](const ClassStats& c) { return c.camera_objects; });
  row_u("Camera", "IDs", [](const ClassStats& c) { return c.camera_ids; });
  row_u("Radar", "Frames", [](const ClassStats& c) { return c.radar_frames; });
  row_u("Radar", "Objects", [](const ClassStats& c) { return c.radar_objects; });
  row_u("Radar", "IDs", [](const ClassStats& c) { return c.radar_ids; });
  row_d("Average Points", [](const ClassStats& c) { return c.mean_points(); });
  row_d("Average Power (dB)", [](const ClassStats& c) { return c.mean_power_db(); });
  row_d("Average radial velocity (m/s)", [](const ClassStats& c) { return c.mean_speed_mps(); });
  return out;
}

Status draw_radar_overlay(const std::string& root, const std::string& sequence, std::uint32_t frame,
                          const std::string& out_path, int max_width_px) {
  auto ds = dataset::Dataset::open(root);
  if (!ds) return ds.status();
  auto seq = ds->sequence(sequence);
  if (!seq) return seq.status();
  auto info = dataset::read_seqinfo(seq->seqinfo);
  if (!info) return info.status();
  const auto frames = dataset::radar_frames(*seq);
  if (frames.empty()) return error(StatusCode::kNotFound, "no radar files in " + seq->radar_dir);
  std::uint32_t radar_frame = frames.front();
  for (std::uint32_t f : frames) {
    if (std::abs(static_cast<long>(f) - static_cast<long>(frame)) <
        std::abs(static_cast<long>(radar_frame) - static_cast<long>(frame))) {
      radar_frame = f;
    }
  }
  const std::string image_path = seq->image_in(*info, radar_frame);
  cv::Mat image = cv::imread(image_path, cv::IMREAD_COLOR);
  if (image.empty()) return error(StatusCode::kNotFound, "cannot read image " + image_path);
  auto scan = dataset::read_radar_csv(seq->radar(radar_frame));
  if (!scan) return scan.status();
  // Points without u, v in the CSV (raw sensor output) are projected with the sequence's calibration.
  auto camera = viz::sequence_camera(*seq, *info, radar_frame);
  const viz::UvFill fill = viz::fill_missing_uv(scan->points, camera ? &*camera : nullptr,
                                                camera ? std::string() : camera.status().message());
  if (fill.no_calibration > 0) {
    log::get().warn("{}: {}", seq->radar(radar_frame), fill.summary());
  } else {
    log::get().info("{}: {}", seq->radar(radar_frame), fill.summary());
  }
  auto gt = dataset::read_gt(seq->gt);
  if (!gt) return gt.status();
  const double scale = image.cols > max_width_px ? static_cast<double>(max_width_px) / image.cols : 1.0;
  if (scale < 1.0) cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
  for (const auto& row : gt->rows) {
    if (row.frame != radar_frame) continue;
    cv::rectangle(
        image,
        cv::Rect2d(row.box.left * scale, row.box.top * scale, row.box.width * scale, row.box.height * scale),
        cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  cv::Mat lut(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i)
    lut.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::Mat colors;
  cv::applyColorMap(lut, colors, cv::COLORMAP_JET);
  for (const RadarPoint& p : scan->points) {
    if (!(p.flags & kPointHasUv) || (p.flags & (kPointOutsideImage | kPointBehindCamera))) continue;
    const int index = std::max(0, std::min(255, static_cast<int>(p.range_m / 200.0 * 255.0)));
    const cv::Vec3b c = colors.at<cv::Vec3b>(0, index);
    const int radius = std::max(
        1, static_cast<int>(std::lround((1.0 + std::max(0.0, static_cast<double>(p.power_db)) / 5.0) *
                                        std::max(scale, 0.5))));
    cv::circle(image, cv::Point(static_cast<int>(p.u_px * scale), static_cast<int>(p.v_px * scale)), radius,
               cv::Scalar(c[0], c[1], c[2]), -1, cv::LINE_AA);
  }
  if (!cv::imwrite(out_path, image, {cv::IMWRITE_JPEG_QUALITY, 85})) {
    return error(StatusCode::kIoError, "cannot write " + out_path);
  }
  return Status::ok();
}

}  // namespace usvt::sim
