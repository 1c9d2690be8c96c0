#include "usvt/ingest/replay_source.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "usvt/common/jpeg_header.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/nav_csv.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/dataset/radar_csv.hpp"

namespace usvt::ingest {
namespace {

constexpr std::int64_t kNoStamp = std::numeric_limits<std::int64_t>::max();
enum StreamIndex : std::size_t { kCamera = 0, kRadar = 1, kGps = 2, kImu = 3, kStreamCount = 4 };

std::int64_t seconds_to_ns(double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

void log_report(const dataset::ParseReport& report) {
  for (const std::string& message : report.messages())
    usvt::log::get().warn("replay: {}", message);
}

bool is_jpeg_extension(const std::string& ext) {
  std::string lower;
  for (const char c : ext)
    lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return lower == ".jpg" || lower == ".jpeg";
}

}  // namespace

std::int64_t stamp_of(const ReplayEvent& event) {
  return std::visit([](const auto& e) { return e.stamp_ns; }, event);
}

const char* kind_name(const ReplayEvent& event) {
  static constexpr std::array<const char*, 5> kNames = {"camera", "radar", "gps", "imu", "end"};
  return kNames[event.index()];
}

Status validate(const ReplayOptions& options) {
  if (!(options.start_offset_s >= 0.0) || !std::isfinite(options.start_offset_s)) {
    return error(StatusCode::kInvalidArgument, "replay start_offset_s must be >= 0");
  }
  if (!(options.duration_s >= 0.0) || !std::isfinite(options.duration_s)) {
    return error(StatusCode::kInvalidArgument, "replay duration_s must be >= 0 (0: to the end)");
  }
  return Status::ok();
}

std::vector<std::pair<std::string, std::uint64_t>> health_counters(const ReplayCounters& c) {
  return {{"replay_camera_frames", c.camera_frames},
          {"replay_radar_scans", c.radar_scans},
          {"replay_gps_fixes", c.gps_fixes},
          {"replay_imu_samples", c.imu_samples},
          {"replay_bytes_read", c.bytes_read},
          {"replay_missing_files", c.missing_files},
          {"replay_corrupt_images", c.corrupt_images},
          {"replay_bad_files", c.bad_files},
          {"replay_bad_rows", c.bad_rows},
          {"replay_out_of_order", c.out_of_order},
          {"replay_passes", c.passes}};
}

struct ReplaySource::Streams {
  std::vector<std::int64_t> camera_stamps;  // index = frame - 1
  std::vector<std::uint32_t> radar_frames;
  std::vector<GpsFix> gps;
  std::vector<ImuSample> imu;
  std::optional<RadarScan> first_radar;  // read at open, reused by the first pass

  // Cursors of the current pass.
  std::size_t camera_next = 0;
  std::size_t radar_next = 0;
  std::size_t gps_next = 0;
  std::size_t imu_next = 0;
  std::optional<RadarScan> radar_head;
  std::array<std::int64_t, kStreamCount> last_stamp{};
  std::array<bool, kStreamCount> has_last{};

  std::uint32_t pass = 0;
  std::int64_t period_ns = 0;
  bool done = false;
  EndOfSequence pass_summary;
  std::int64_t last_base_stamp = std::numeric_limits<std::int64_t>::min();

  void start_pass() {
    camera_next = radar_next = gps_next = imu_next = 0;
    radar_head.reset();
    has_last.fill(false);
    last_base_stamp = std::numeric_limits<std::int64_t>::min();
  }
};

Expected<std::unique_ptr<ReplaySource>> ReplaySource::open(const std::string& root,
                                                           const std::string& sequence,
                                                           const ReplayOptions& options) {
  auto dataset = dataset::Dataset::open(root);
  if (!dataset) return dataset.status();
  auto paths = dataset->sequence(sequence);
  if (!paths) return paths.status();
  return open(*paths, options);
}

Expected<std::unique_ptr<ReplaySource>> ReplaySource::open(const dataset::SequencePaths& paths,
                                                           const ReplayOptions& options) {
  USVT_RETURN_IF_ERROR(validate(options));
  auto info = dataset::read_seqinfo(paths.seqinfo);
  if (!info) return info.status();
  auto& logger = usvt::log::get();

  auto streams = std::make_unique<Streams>();
  streams->radar_frames = dataset::radar_frames(paths);
  dataset::ParseReport report;
  if (auto gps = dataset::read_gps_csv(paths.gps, &report)) {
    streams->gps = std::move(*gps);
  } else {
    logger.info("replay {}: no GPS stream ({})", paths.name, gps.status().to_string());
  }
  if (auto imu = dataset::read_imu_csv(paths.imu, &report)) {
    streams->imu = std::move(*imu);
  } else {
    logger.info("replay {}: no IMU stream ({})", paths.name, imu.status().to_string());
  }

  const std::int64_t frame_period_ns = static_cast<std::int64_t>(std::llround(1e9 / info->frame_rate_hz));
  // Start of derived camera stamps: the first radar scan's stamp moved back to frame 1, else GPS/IMU.
  std::int64_t camera_start_ns = 0;
  if (!streams->radar_frames.empty()) {
    const std::uint32_t frame = streams->radar_frames.front();
    auto scan = dataset::read_radar_csv(paths.radar(frame), {}, &report);
    if (scan && scan->stamp_ns != 0) {
      camera_start_ns = scan->stamp_ns - static_cast<std::int64_t>(frame - 1) * frame_period_ns;
      streams->first_radar = std::move(*scan);
    }
  }
  if (!streams->first_radar) {
    if (!streams->gps.empty()) {
      camera_start_ns = streams->gps.front().stamp_ns;
    } else if (!streams->imu.empty()) {
      camera_start_ns = streams->imu.front().stamp_ns;
    }
  }
  auto stamps = dataset::camera_timestamps(paths, *info, camera_start_ns, &report);
  if (!stamps) return stamps.status();
  streams->camera_stamps = std::move(*stamps);
  log_report(report);

  ReplayPlan plan;
  plan.paths = paths;
  plan.info = *info;
  plan.radar_files = streams->radar_frames.size();
  plan.gps_fixes = streams->gps.size();
  plan.imu_samples = streams->imu.size();
  plan.frame_period_ns = frame_period_ns;
  std::int64_t t0 = kNoStamp;
  if (!streams->camera_stamps.empty()) t0 = std::min(t0, streams->camera_stamps.front());
  if (streams->first_radar) t0 = std::min(t0, streams->first_radar->stamp_ns);
  if (!streams->gps.empty()) t0 = std::min(t0, streams->gps.front().stamp_ns);
  if (!streams->imu.empty()) t0 = std::min(t0, streams->imu.front().stamp_ns);
  plan.first_stamp_ns = t0 == kNoStamp ? 0 : t0;
  plan.window_start_ns = plan.first_stamp_ns + seconds_to_ns(options.start_offset_s);
  plan.window_end_ns =
      options.duration_s > 0.0 ? plan.window_start_ns + seconds_to_ns(options.duration_s) : kNoStamp;
  if (options.streams.camera) {
    for (const std::int64_t stamp : streams->camera_stamps) {
      if (stamp >= plan.window_start_ns && stamp < plan.window_end_ns) ++plan.camera_frames;
    }
  }

  auto source = std::unique_ptr<ReplaySource>(new ReplaySource(std::move(plan), options, std::move(streams)));
  {
    std::lock_guard<std::mutex> lock(source->mutex_);
    source->counters_.bad_rows += report.bad_rows();
  }
  logger.info("replay {}: {} camera frames in window, {} radar files, {} GPS fixes, {} IMU samples, t0 {} ns",
              paths.name, source->plan_.camera_frames, source->plan_.radar_files, source->plan_.gps_fixes,
              source->plan_.imu_samples, source->plan_.first_stamp_ns);
  if (options.read_ahead > 0) source->reader_ = std::thread([s = source.get()] { s->reader_loop(); });
  return source;
}

ReplaySource::ReplaySource(ReplayPlan plan, ReplayOptions options, std::unique_ptr<Streams> streams)
    : plan_(std::move(plan)), options_(options), streams_(std::move(streams)) {
  streams_->pass_summary.sequence = plan_.info.name;
}

ReplaySource::~ReplaySource() {
  stop();
  if (reader_.joinable()) reader_.join();
}

void ReplaySource::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  not_full_.notify_all();
  not_empty_.notify_all();
}

ReplayCounters ReplaySource::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

void ReplaySource::reader_loop() {
  while (!stop_.load()) {
    std::optional<ReplayEvent> event = produce();
    const bool end = !event.has_value();
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return stop_.load() || queue_.size() < options_.read_ahead; });
    if (stop_.load()) return;
    queue_.push_back(std::move(event));
    lock.unlock();
    not_empty_.notify_one();
    if (end) return;
  }
}

std::optional<ReplayEvent> ReplaySource::next() {
  std::optional<ReplayEvent> event;
  if (options_.read_ahead == 0) {
    if (stop_.load() || finished_) return std::nullopt;
    event = produce();
  } else {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return stop_.load() || finished_ || !queue_.empty(); });
    if (stop_.load() || finished_) return std::nullopt;
    event = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    not_full_.notify_one();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!event) {
    finished_ = true;
    return std::nullopt;
  }
  switch (event->index()) {
    case kCamera:
      ++counters_.camera_frames;
      break;
    case kRadar:
      ++counters_.radar_scans;
      break;
    case kGps:
      ++counters_.gps_fixes;
      break;
    case kImu:
      ++counters_.imu_samples;
      break;
    default:
      ++counters_.passes;
      break;
  }
  return event;
}

std::optional<ReplayEvent> ReplaySource::produce() {
  Streams& s = *streams_;
  auto& logger = usvt::log::get();
  const std::int64_t window_start = plan_.window_start_ns;
  const std::int64_t window_end = plan_.window_end_ns;
  const auto count = [&](std::uint64_t ReplayCounters::*field, std::uint64_t n = 1) {
    std::lock_guard<std::mutex> lock(mutex_);
    counters_.*field += n;
  };
  // Skips samples of a stream that go back in time; true if `stamp` may be emitted.
  const auto in_order = [&](std::size_t stream, std::int64_t stamp, const char* what) {
    if (s.has_last[stream] && stamp < s.last_stamp[stream]) {
      logger.warn("replay {}: {} stamp {} ns earlier than the previous {} ns: skipped", plan_.info.name, what,
                  stamp, s.last_stamp[stream]);
      count(&ReplayCounters::out_of_order);
      return false;
    }
    return true;
  };

  while (!s.done && !stop_.load()) {
    std::array<std::int64_t, kStreamCount> head;
    head.fill(kNoStamp);

    // Camera: frames before the window are passed over without reading.
    while (options_.streams.camera && s.camera_next < s.camera_stamps.size()) {
      const std::int64_t stamp = s.camera_stamps[s.camera_next];
      if (stamp < window_start || !in_order(kCamera, stamp, "camera frame")) {
        ++s.camera_next;
        continue;
      }
      if (stamp < window_end) head[kCamera] = stamp;
      break;
    }
    // Radar: the next scan is read to learn its stamp.
    while (options_.streams.radar && !s.radar_head && s.radar_next < s.radar_frames.size()) {
      const std::uint32_t frame = s.radar_frames[s.radar_next++];
      std::optional<RadarScan> scan;
      if (s.pass == 0 && s.first_radar && s.first_radar->frame == frame) {
        scan = std::move(s.first_radar);
        s.first_radar.reset();
      } else {
        dataset::ParseReport report;
        const std::string path = plan_.paths.radar(frame);
        auto read = dataset::read_radar_csv(path, {}, &report);
        log_report(report);
        count(&ReplayCounters::bad_rows, report.bad_rows());
        if (!read) {
          logger.warn("replay {}: radar scan skipped: {}", plan_.info.name, read.status().to_string());
          count(read.status().code() == StatusCode::kNotFound ? &ReplayCounters::missing_files
                                                              : &ReplayCounters::bad_files);
          continue;
        }
        scan = std::move(*read);
      }
      scan->frame = frame;
      scan->sequence = plan_.info.name;
      if (scan->stamp_ns == 0 && frame >= 1 && frame <= s.camera_stamps.size()) {
        scan->stamp_ns = s.camera_stamps[frame - 1];
      }
      if (scan->stamp_ns < window_start || !in_order(kRadar, scan->stamp_ns, "radar scan")) continue;
      s.radar_head = std::move(scan);
    }
    if (s.radar_head && s.radar_head->stamp_ns < window_end) head[kRadar] = s.radar_head->stamp_ns;
    while (options_.streams.gps && s.gps_next < s.gps.size()) {
      const std::int64_t stamp = s.gps[s.gps_next].stamp_ns;
      if (stamp < window_start || !in_order(kGps, stamp, "GPS fix")) {
        ++s.gps_next;
        continue;
      }
      if (stamp < window_end) head[kGps] = stamp;
      break;
    }
    while (options_.streams.imu && s.imu_next < s.imu.size()) {
      const std::int64_t stamp = s.imu[s.imu_next].stamp_ns;
      if (stamp < window_start || !in_order(kImu, stamp, "IMU sample")) {
        ++s.imu_next;
        continue;
      }
      if (stamp < window_end) head[kImu] = stamp;
      break;
    }

    // Earliest head; std::min_element keeps the first of equal stamps, i.e. the fixed stream order.
    const auto chosen = static_cast<std::size_t>(std::min_element(head.begin(), head.end()) - head.begin());
    if (head[chosen] == kNoStamp) {
      // End of the pass.
      EndOfSequence summary = s.pass_summary;
      summary.pass = s.pass;
      const bool emitted_any = s.last_base_stamp != std::numeric_limits<std::int64_t>::min();
      if (s.pass == 0 && emitted_any) s.period_ns = s.last_base_stamp - window_start + plan_.frame_period_ns;
      const bool more = emitted_any && (options_.passes == 0 || s.pass + 1 < options_.passes);
      summary.final = !more;
      s.pass_summary = EndOfSequence{};
      s.pass_summary.sequence = plan_.info.name;
      if (more) {
        ++s.pass;
        s.start_pass();
      } else {
        s.done = true;
      }
      return ReplayEvent(std::move(summary));
    }

    const std::int64_t offset = static_cast<std::int64_t>(s.pass) * s.period_ns;
    const std::int64_t base_stamp = head[chosen];
    s.has_last[chosen] = true;
    s.last_stamp[chosen] = base_stamp;
    std::optional<ReplayEvent> event;
    switch (chosen) {
      case kCamera: {
        const auto frame = static_cast<std::uint32_t>(s.camera_next + 1);
        ++s.camera_next;
        auto read = camera_frame(frame, base_stamp + offset);
        if (!read) continue;
        s.pass_summary.last_frame = std::max(s.pass_summary.last_frame, frame);
        ++s.pass_summary.camera_frames;
        event = ReplayEvent(std::move(*read));
        break;
      }
      case kRadar: {
        RadarScan scan = std::move(*s.radar_head);
        s.radar_head.reset();
        scan.stamp_ns += offset;
        ++s.pass_summary.radar_scans;
        event = ReplayEvent(std::move(scan));
        break;
      }
      case kGps: {
        GpsFix fix = s.gps[s.gps_next++];
        fix.stamp_ns += offset;
        ++s.pass_summary.gps_fixes;
        event = ReplayEvent(fix);
        break;
      }
      default: {
        ImuSample sample = s.imu[s.imu_next++];
        sample.stamp_ns += offset;
        ++s.pass_summary.imu_samples;
        event = ReplayEvent(sample);
        break;
      }
    }
    s.last_base_stamp = base_stamp;
    s.pass_summary.stamp_ns = base_stamp + offset;
    return event;
  }
  return std::nullopt;
}

std::optional<CameraFrame> ReplaySource::camera_frame(std::uint32_t frame, std::int64_t stamp_ns) {
  if (!options_.camera_pixels) {
    CameraFrame header = dataset::camera_frame_without_pixels(plan_.paths, plan_.info, frame, stamp_ns);
    header.sequence = plan_.info.name;
    return header;
  }
  auto& logger = usvt::log::get();
  const auto count = [&](std::uint64_t ReplayCounters::*field, std::uint64_t n = 1) {
    std::lock_guard<std::mutex> lock(mutex_);
    counters_.*field += n;
  };
  auto read = dataset::read_camera_frame(plan_.paths, plan_.info, frame, stamp_ns);
  if (!read) {
    logger.warn("replay {}: camera frame {} skipped: {}", plan_.info.name, frame, read.status().to_string());
    count(read.status().code() == StatusCode::kNotFound ? &ReplayCounters::missing_files
                                                        : &ReplayCounters::bad_files);
    return std::nullopt;
  }
  count(&ReplayCounters::bytes_read, read->data.size());
  if (options_.verify_jpeg && is_jpeg_extension(plan_.info.im_ext)) {
    auto jpeg = check_jpeg(read->data.data(), read->data.size());
    if (!jpeg) {
      logger.warn("replay {}: camera frame skipped: {}: {}", plan_.info.name,
                  plan_.paths.image_in(plan_.info, frame), jpeg.status().message());
      count(&ReplayCounters::corrupt_images);
      return std::nullopt;
    }
    read->width_px = jpeg->width_px;
    read->height_px = jpeg->height_px;
  }
  read->sequence = plan_.info.name;
  read->frame = frame;
  return std::move(*read);
}

}  // namespace usvt::ingest
