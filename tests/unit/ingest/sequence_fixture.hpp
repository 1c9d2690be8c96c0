#pragma once
// Writes a small USVTrack-layout sequence with usvt::dataset's writers, for the ingest tests and benchmark.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/dataset/seqinfo.hpp"

namespace usvt::ingest::testing {

struct SequenceSpec {
  std::string name = "seq01";
  std::uint32_t frames = 10;
  double frame_rate_hz = 10.0;
  int width_px = 64;
  int height_px = 48;
  std::int64_t start_ns = 1'700'000'000'000'000'000;  // camera frame 1
  std::int64_t radar_delay_ns = 30'000'000;           // radar scan of frame f at camera(f) + delay
  std::vector<std::uint32_t> frames_without_radar = {4};
  std::size_t radar_points = 5;
  double gps_rate_hz = 10.0;  // GPS at camera(1) + 50 ms + k / rate
  double imu_rate_hz = 50.0;  // IMU at camera(1) + k / rate (ties with camera stamps)
  int jpeg_quality = 90;
  bool write_timestamps = true;
};

struct WrittenSequence {
  dataset::SequencePaths paths;
  dataset::SeqInfo info;
  std::vector<std::int64_t> camera_stamps;
  std::vector<std::vector<std::uint8_t>> jpegs;  // index frame - 1
  std::vector<RadarScan> radar;                  // in frame order
  std::vector<GpsFix> gps;
  std::vector<ImuSample> imu;
  std::int64_t end_ns = 0;  // last camera stamp + one period
};

inline std::string fresh_dir(const std::string& tag) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("usvt_ingest_" + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Deterministic image content: a gradient whose level depends on the frame (so frames differ).
inline cv::Mat test_image(int width, int height, std::uint32_t frame) {
  cv::Mat image(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<std::uint8_t>((x * 4 + static_cast<int>(frame) * 20) % 256),
                    static_cast<std::uint8_t>((y * 5) % 256), static_cast<std::uint8_t>((frame * 37) % 256));
    }
  }
  return image;
}

inline WrittenSequence write_sequence(const std::string& root, const SequenceSpec& spec) {
  WrittenSequence out;
  out.paths = dataset::SequencePaths::make(root, dataset::Split::kTrain, spec.name);
  if (!out.paths.create_directories()) throw std::runtime_error("cannot create sequence directories");
  out.info.name = spec.name;
  out.info.frame_rate_hz = spec.frame_rate_hz;
  out.info.seq_length = spec.frames;
  out.info.im_width_px = static_cast<std::uint32_t>(spec.width_px);
  out.info.im_height_px = static_cast<std::uint32_t>(spec.height_px);
  if (!dataset::write_seqinfo(out.paths.seqinfo, out.info)) throw std::runtime_error("write seqinfo");
  const auto period = static_cast<std::int64_t>(1e9 / spec.frame_rate_hz);
  for (std::uint32_t f = 1; f <= spec.frames; ++f) {
    out.camera_stamps.push_back(spec.start_ns + static_cast<std::int64_t>(f - 1) * period);
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", test_image(spec.width_px, spec.height_px, f), jpeg,
                 {cv::IMWRITE_JPEG_QUALITY, spec.jpeg_quality});
    if (!dataset::write_file_bytes(out.paths.image_in(out.info, f), jpeg))
      throw std::runtime_error("write jpeg");
    out.jpegs.push_back(std::move(jpeg));
    bool has_radar = true;
    for (const std::uint32_t skip : spec.frames_without_radar)
      has_radar = has_radar && skip != f;
    if (!has_radar) continue;
    RadarScan scan;
    scan.sequence = spec.name;
    scan.frame = f;
    scan.stamp_ns = out.camera_stamps.back() + spec.radar_delay_ns;
    for (std::size_t i = 0; i < spec.radar_points; ++i) {
      RadarPoint p;
      p.range_m = 10.0F + static_cast<float>(i) + 0.25F * static_cast<float>(f);
      p.doppler_mps = -0.5F + 0.125F * static_cast<float>(i);
      p.azimuth_deg = 5.0F * static_cast<float>(i) - 10.0F;
      p.elevation_deg = 1.5F;
      p.power_db = 12.0F + static_cast<float>(i);
      p.x_m = p.range_m;
      p.y_m = 0.5F * static_cast<float>(i);
      p.z_m = -0.25F;
      scan.points.push_back(p);
    }
    if (!dataset::write_radar_csv(out.paths.radar(f), scan)) throw std::runtime_error("write radar");
    out.radar.push_back(scan);
  }
  out.end_ns = out.camera_stamps.back() + period;
  if (spec.write_timestamps && !dataset::write_camera_timestamps(out.paths.timestamps, out.camera_stamps)) {
    throw std::runtime_error("write timestamps");
  }
  for (std::int64_t k = 0;; ++k) {
    const std::int64_t stamp =
        spec.start_ns + 50'000'000 + static_cast<std::int64_t>(k * 1e9 / spec.gps_rate_hz);
    if (stamp >= out.end_ns) break;
    GpsFix fix;
    fix.stamp_ns = stamp;
    fix.latitude_deg = 31.2304 + 1e-5 * static_cast<double>(k);
    fix.longitude_deg = 121.4737 - 2e-5 * static_cast<double>(k);
    fix.altitude_m = 4.5;
    fix.satellites = 11;
    fix.true_heading_deg = 87.5;
    fix.magnetic_heading_deg = 92.25;
    fix.ground_speed_mps = 1.5;
    out.gps.push_back(fix);
  }
  if (!dataset::write_gps_csv(out.paths.gps, out.gps)) throw std::runtime_error("write gps");
  for (std::int64_t k = 0;; ++k) {
    const std::int64_t stamp = spec.start_ns + static_cast<std::int64_t>(k * 1e9 / spec.imu_rate_hz);
    if (stamp >= out.end_ns) break;
    ImuSample s;
    s.stamp_ns = stamp;
    s.pitch_deg = 0.5;
    s.roll_deg = -1.25 + 0.01 * static_cast<double>(k);
    s.yaw_deg = 87.0;
    s.angular_velocity_radps[2] = 0.02;
    s.linear_velocity_mps[0] = 1.5;
    s.magnetic_field_ut[1] = 40.0;
    out.imu.push_back(s);
  }
  if (!dataset::write_imu_csv(out.paths.imu, out.imu)) throw std::runtime_error("write imu");
  return out;
}

}  // namespace usvt::ingest::testing
