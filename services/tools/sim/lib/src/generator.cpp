#include "usvt/sim/generator.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/sim/render.hpp"
#include "usvt/sim/sensors.hpp"
#include "usvt/sim/view.hpp"
#include "usvt/sim/world.hpp"

namespace usvt::sim {

namespace {

// Sub-streams of the sequence seed, one per model, so that changing one model leaves the others' draws alone.
enum Stream : std::uint64_t {
  kWorldStream = 1,
  kRadarStream,
  kGpsStream,
  kImuStream,
  kDetStream,
  kDropletStream,
  kRenderStream
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double round2(double v) {
  return std::round(v * 100.0) / 100.0;
}

Status write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return error(StatusCode::kIoError, "cannot write " + path);
  out << text;
  out.close();
  if (!out) return error(StatusCode::kIoError, "write failed: " + path);
  return Status::ok();
}

// Where each annotated target really is (hull centre on the waterline): in the radar frame of its frame, as
// latitude / longitude the way the simulated GPS encodes positions, and its speed and course over ground:
// gt/radar_truth.csv, to measure the trackers' radar positions and world-frame state against
// (docs/fusion.md).
std::string radar_truth_csv(const Scenario& s, const std::vector<FrameView>& views, const World& world,
                            const SensorRig& rig) {
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  constexpr double kHalfStepS = 0.05;  // velocity by central difference
  std::string out = "frame,id,x_m,y_m,range_m,bearing_deg,latitude_deg,longitude_deg,speed_mps,course_deg\n";
  char line[256];
  for (const FrameView& view : views) {
    const Eigen::Isometry3d w_to_r = rig.world_to_radar(view.ego.pose);
    for (const TargetView& tv : view.targets) {
      if (!tv.annotated) continue;
      const Target& target = world.targets()[tv.target_index];
      const Eigen::Vector3d w = world.target_pose(target, view.t_s).position_m;
      const Eigen::Vector3d p = w_to_r * w;
      const auto en = world_to_east_north(s, w.x(), w.y());
      const auto [lat, lon] = east_north_to_geodetic(s, en.first, en.second);
      const Eigen::Vector3d ahead = world.target_pose(target, view.t_s + kHalfStepS).position_m;
      const Eigen::Vector3d behind =
          world.target_pose(target, std::max(0.0, view.t_s - kHalfStepS)).position_m;
      const double dt = view.t_s + kHalfStepS - std::max(0.0, view.t_s - kHalfStepS);
      const auto v = world_to_east_north(s, (ahead.x() - behind.x()) / dt, (ahead.y() - behind.y()) / dt);
      double course = std::atan2(v.first, v.second) * kRadToDeg;
      if (course < 0.0) course += 360.0;
      std::snprintf(line, sizeof line, "%u,%d,%.3f,%.3f,%.3f,%.3f,%.8f,%.8f,%.3f,%.2f\n", view.frame, tv.id,
                    p.x(), p.y(), std::hypot(p.x(), p.y()), std::atan2(p.y(), p.x()) * kRadToDeg, lat, lon,
                    std::hypot(v.first, v.second), course);
      out += line;
    }
  }
  return out;
}

// The calibration as the scenario writes it: the true one, or with the radar extrinsic off by
// radar.calibration_error_deg / _m (the file believes the radar is turned and shifted by that).
Calibration calibration_as_written(const Scenario& s, const Calibration& truth) {
  const auto& deg = s.radar.calibration_error_deg;
  const auto& m = s.radar.calibration_error_m;
  if (deg == std::array<double, 3>{0.0, 0.0, 0.0} && m == std::array<double, 3>{0.0, 0.0, 0.0}) return truth;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
  error.linear() = (Eigen::AngleAxisd(deg[0] * kDegToRad, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(deg[1] * kDegToRad, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(deg[2] * kDegToRad, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  error.translation() = Eigen::Vector3d(m[0], m[1], m[2]);
  Eigen::Matrix4d t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      t(r, c) = truth.radar_to_camera[static_cast<std::size_t>(r * 4 + c)];
  const Eigen::Matrix4d written = t * error.matrix();
  Calibration out = truth;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      out.radar_to_camera[static_cast<std::size_t>(r * 4 + c)] = written(r, c);
  return out;
}

}  // namespace

std::string radar_truth_path(const dataset::SequencePaths& paths) {
  return (std::filesystem::path(paths.gt).parent_path() / "radar_truth.csv").string();
}

Expected<SequenceReport> generate_sequence(const Scenario& s, const std::string& root,
                                           const GenerateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const dataset::Split split = s.split == "test" ? dataset::Split::kTest : dataset::Split::kTrain;
  const dataset::SequencePaths paths = dataset::SequencePaths::make(root, split, s.name);
  USVT_RETURN_IF_ERROR(paths.create_directories());
  {
    // The per-frame calibration directory is not among the layout's writer directories.
    std::error_code ec;
    std::filesystem::create_directories(paths.calib_txt_dir, ec);
    if (ec) return error(StatusCode::kIoError, "cannot create " + paths.calib_txt_dir + ": " + ec.message());
  }

  auto rig_or = SensorRig::make(s);
  if (!rig_or) return rig_or.status();
  const SensorRig rig = std::move(*rig_or);
  Rng world_rng(mix_seed(s.seed, kWorldStream));
  const World world = World::build(s, world_rng);
  Rng droplet_rng(mix_seed(s.seed, kDropletStream));
  std::vector<Droplet> droplets = draw_droplets(s, droplet_rng);

  SequenceReport report;
  report.name = s.name;
  report.split = s.split;
  report.frames = s.frame_count();
  const auto start_ns = static_cast<std::int64_t>(std::llround(s.start_time_s * 1e9));

  // Camera views and ground truth.
  std::vector<FrameView> views;
  views.reserve(report.frames);
  std::vector<std::int64_t> stamps;
  std::vector<dataset::GtRow> gt;
  for (std::uint32_t f = 1; f <= report.frames; ++f) {
    const double t = static_cast<double>(f - 1) / s.camera.fps;
    views.push_back(compute_frame_view(world, rig, s, f, t));
    stamps.push_back(start_ns + static_cast<std::int64_t>(std::llround(t * 1e9)));
    for (const TargetView& tv : views.back().targets) {
      if (!tv.annotated) continue;
      dataset::GtRow row;
      row.frame = f;
      row.id = tv.id;
      row.box = {round2(tv.box.left), round2(tv.box.top), round2(tv.box.width), round2(tv.box.height)};
      row.active = true;
      row.class_id = static_cast<int>(tv.object_class);
      row.visibility = std::round(tv.visibility * 1000.0) / 1000.0;
      gt.push_back(row);
    }
  }
  report.gt_rows = gt.size();
  USVT_RETURN_IF_ERROR(dataset::write_gt(paths.gt, gt, dataset::ClassNumbering::kOneBased));
  USVT_RETURN_IF_ERROR(write_text(radar_truth_path(paths), radar_truth_csv(s, views, world, rig)));

  Rng det_rng(mix_seed(s.seed, kDetStream));
  std::vector<dataset::DetRow> det;
  for (const FrameView& view : views) {
    auto rows = simulate_detections(s, view, droplets, det_rng);
    for (auto& row : rows) {
      row.box = {round2(row.box.left), round2(row.box.top), round2(row.box.width), round2(row.box.height)};
      row.confidence = std::round(row.confidence * 1e4) / 1e4;
    }
    det.insert(det.end(), rows.begin(), rows.end());
  }
  report.det_rows = det.size();
  USVT_RETURN_IF_ERROR(dataset::write_det(paths.det, det));

  // Radar scans, one file per camera frame that has a scan.
  const RadarModel radar(s, world, rig);
  Rng radar_rng(mix_seed(s.seed, kRadarStream));
  dataset::RadarCsvWriteOptions radar_options;
  radar_options.label_numbering = dataset::ClassNumbering::kOneBased;
  for (const RadarScanTime& when : radar_schedule(s)) {
    const FrameView& view = views[when.frame - 1];
    std::vector<double> occlusion(view.targets.size(), 0.0);
    for (std::size_t i = 0; i < view.targets.size(); ++i)
      occlusion[i] = view.targets[i].occlusion;
    RadarScan scan = radar.scan(when, start_ns, occlusion, radar_rng);
    report.radar_points += scan.points.size();
    ++report.radar_scans;
    USVT_RETURN_IF_ERROR(dataset::write_radar_csv(paths.radar(when.frame), scan, radar_options));
  }

  Rng gps_rng(mix_seed(s.seed, kGpsStream));
  const auto gps = simulate_gps(s, world, start_ns, gps_rng);
  report.gps_fixes = gps.size();
  USVT_RETURN_IF_ERROR(dataset::write_gps_csv(paths.gps, gps));
  Rng imu_rng(mix_seed(s.seed, kImuStream));
  const auto imu = simulate_imu(s, world, start_ns, imu_rng);
  report.imu_samples = imu.size();
  USVT_RETURN_IF_ERROR(dataset::write_imu_csv(paths.imu, imu));

  const Calibration written = calibration_as_written(s, rig.calibration());
  USVT_RETURN_IF_ERROR(dataset::write_calibration_yaml(paths.calib_yaml, written));
  USVT_RETURN_IF_ERROR(dataset::write_calibration_txt(paths.calib_txt(1), written));

  dataset::SeqInfo info;
  info.name = s.name;
  info.frame_rate_hz = s.camera.fps;
  info.seq_length = report.frames;
  info.im_width_px = static_cast<std::uint32_t>(s.camera.width_px);
  info.im_height_px = static_cast<std::uint32_t>(s.camera.height_px);
  USVT_RETURN_IF_ERROR(dataset::write_seqinfo(paths.seqinfo, info));
  USVT_RETURN_IF_ERROR(dataset::write_camera_timestamps(paths.timestamps, stamps));
  USVT_RETURN_IF_ERROR(write_text(paths.sequence_dir + "/usvt-sim.yaml",
                                  "# Effective usvt-sim scenario of this sequence\n" + to_yaml(s)));

  if (options.write_images) {
    const auto image_start = std::chrono::steady_clock::now();
    const Renderer renderer(s, world, rig, droplets, mix_seed(s.seed, kRenderStream));
    const int threads = std::max(1, options.threads);
    const int previous_cv_threads = cv::getNumThreads();
    if (threads > 1) cv::setNumThreads(1);
    std::atomic<std::uint32_t> next{0};
    std::atomic<std::uint32_t> done{0};
    std::mutex failure_mutex;
    Status failure = Status::ok();
    const std::vector<int> jpeg_params = {cv::IMWRITE_JPEG_QUALITY, s.camera.jpeg_quality};
    const auto work = [&](bool reporter) {
      std::vector<std::uint8_t> bytes;
      for (;;) {
        const std::uint32_t i = next.fetch_add(1);
        if (i >= report.frames) break;
        {
          std::lock_guard<std::mutex> lock(failure_mutex);
          if (!failure.is_ok()) break;
        }
        const cv::Mat image = renderer.render(views[i]);
        Status st = Status::ok();
        if (!cv::imencode(".jpg", image, bytes, jpeg_params)) {
          st = error(StatusCode::kIoError, "JPEG encoding failed for frame " + std::to_string(i + 1));
        } else {
          st = dataset::write_file_bytes(paths.image(i + 1), bytes);
        }
        if (!st.is_ok()) {
          std::lock_guard<std::mutex> lock(failure_mutex);
          if (failure.is_ok()) failure = st;
          break;
        }
        const std::uint32_t finished = done.fetch_add(1) + 1;
        if (reporter && options.progress && (finished % 10 == 0 || finished == report.frames)) {
          options.progress(s.name, finished, report.frames);
        }
      }
    };
    std::vector<std::thread> workers;
    for (int k = 1; k < threads; ++k)
      workers.emplace_back(work, false);
    work(true);
    for (auto& worker : workers)
      worker.join();
    if (threads > 1) cv::setNumThreads(previous_cv_threads);
    if (options.progress) options.progress(s.name, report.frames, report.frames);
    USVT_RETURN_IF_ERROR(failure);
    report.image_seconds = seconds_since(image_start);
  }
  report.seconds = seconds_since(start);
  return report;
}

Expected<std::vector<Scenario>> suite_scenarios(const std::string& suite_name, std::uint64_t seed,
                                                const SuiteOverrides& overrides) {
  auto entries = suite(suite_name);
  if (!entries) return entries.status();
  std::vector<Scenario> out;
  for (std::size_t i = 0; i < entries->size(); ++i) {
    const SuiteEntry& entry = (*entries)[i];
    auto base = preset(entry.preset);
    if (!base) return base.status();
    Scenario s = std::move(*base);
    s.name = entry.sequence;
    s.split = entry.split;
    s.duration_s = entry.duration_s;
    s.seed = mix_seed(seed, i);
    if (entry.width_px > 0) s.camera.width_px = entry.width_px;
    if (entry.height_px > 0) s.camera.height_px = entry.height_px;
    if (overrides.duration_s > 0.0) s.duration_s = overrides.duration_s;
    if (overrides.frames > 0) s.frames = overrides.frames;
    if (overrides.width_px > 0) s.camera.width_px = overrides.width_px;
    if (overrides.height_px > 0) s.camera.height_px = overrides.height_px;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace usvt::sim
