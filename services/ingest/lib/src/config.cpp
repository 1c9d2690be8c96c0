#include "usvt/ingest/config.hpp"

#include <cmath>
#include <string>

namespace usvt::ingest {
namespace {

std::int64_t ms_to_ns(double ms) {
  return static_cast<std::int64_t>(std::llround(ms * 1e6));
}

SensorClockConfig load_clock(config::ConfigReader& r, const std::string& prefix) {
  SensorClockConfig clock;
  clock.use_sensor_time = r.optional<bool>(prefix + ".use_sensor_time", true);
  const double latency_ms = r.optional<double>(prefix + ".latency_ms", 0.0);
  if (!(latency_ms >= 0.0)) r.reject(prefix + ".latency_ms", "must be >= 0");
  clock.latency_ns = ms_to_ns(latency_ms);
  const int window = r.optional<int>(prefix + ".offset_window", 101);
  if (window < 1) r.reject(prefix + ".offset_window", "must be >= 1");
  clock.offset_window = static_cast<std::size_t>(window < 1 ? 1 : window);
  return clock;
}

UdpListenConfig load_listen(config::ConfigReader& r, const std::string& prefix, bool enabled) {
  UdpListenConfig listen;
  listen.bind_address = r.optional<std::string>(prefix + ".bind_address", "0.0.0.0");
  const int port = enabled ? r.required<int>(prefix + ".port") : r.optional<int>(prefix + ".port", 0);
  if (port < 0 || port > 65535 || (enabled && port == 0)) r.reject(prefix + ".port", "must be in 1..65535");
  listen.port = static_cast<std::uint16_t>(port < 0 || port > 65535 ? 0 : port);
  return listen;
}

}  // namespace

IngestConfig load_ingest_config(config::ConfigReader& r) {
  IngestConfig c;
  const std::string mode = r.required<std::string>("ingest.mode");
  if (mode == "replay") {
    c.mode = IngestMode::kReplay;
  } else if (mode == "live") {
    c.mode = IngestMode::kLive;
  } else {
    r.reject("ingest.mode", "must be 'replay' or 'live', not '" + mode + "'");
  }

  // Replay.
  ReplayConfig& replay = c.replay;
  replay.dataset_root = r.optional<std::string>("ingest.replay.dataset_root", "");
  replay.sequence = r.optional<std::string>("ingest.replay.sequence", "");
  const std::string pacing = r.optional<std::string>("ingest.replay.pacing", "realtime");
  if (pacing == "realtime") {
    replay.clock.mode = PacingMode::kRealTime;
  } else if (pacing == "lockstep") {
    replay.clock.mode = PacingMode::kLockstep;
  } else {
    r.reject("ingest.replay.pacing", "must be 'realtime' or 'lockstep', not '" + pacing + "'");
  }
  replay.clock.rate = r.optional<double>("ingest.replay.rate", 1.0);
  if (!validate(replay.clock)) r.reject("ingest.replay.rate", "must be > 0");
  ReplayOptions& o = replay.options;
  o.start_offset_s = r.optional<double>("ingest.replay.start_offset_s", 0.0);
  o.duration_s = r.optional<double>("ingest.replay.duration_s", 0.0);
  if (!(o.start_offset_s >= 0.0)) r.reject("ingest.replay.start_offset_s", "must be >= 0");
  if (!(o.duration_s >= 0.0)) r.reject("ingest.replay.duration_s", "must be >= 0 (0: to the end)");
  const bool loop = r.optional<bool>("ingest.replay.loop", false);
  o.passes = loop ? 0U : 1U;
  const int read_ahead = r.optional<int>("ingest.replay.read_ahead", 8);
  if (read_ahead < 0) r.reject("ingest.replay.read_ahead", "must be >= 0");
  o.read_ahead = static_cast<std::size_t>(read_ahead < 0 ? 0 : read_ahead);
  o.verify_jpeg = r.optional<bool>("ingest.replay.verify_jpeg", true);
  o.streams.camera = r.optional<bool>("ingest.replay.streams.camera", true);
  o.streams.radar = r.optional<bool>("ingest.replay.streams.radar", true);
  o.streams.gps = r.optional<bool>("ingest.replay.streams.gps", true);
  o.streams.imu = r.optional<bool>("ingest.replay.streams.imu", true);
  replay.progress_interval_s = r.optional<double>("ingest.replay.progress_interval_s", 1.0);
  if (!(replay.progress_interval_s >= 0.0)) r.reject("ingest.replay.progress_interval_s", "must be >= 0");
  const int window = r.optional<int>("ingest.replay.flow.window_frames", 0);
  if (window < 0 || window > static_cast<int>(kMaxFlowWindowFrames))
    r.reject("ingest.replay.flow.window_frames", "must be in 0.." + std::to_string(kMaxFlowWindowFrames));
  replay.flow.window_frames = window < 0 ? 0U : static_cast<std::uint32_t>(window);
  replay.flow.credit_timeout_s = r.optional<double>("ingest.replay.flow.credit_timeout_s", 5.0);
  if (!(replay.flow.credit_timeout_s > 0.0)) r.reject("ingest.replay.flow.credit_timeout_s", "must be > 0");

  // Live camera.
  LiveConfig& live = c.live;
  live.camera_enabled = r.optional<bool>("ingest.live.camera.enabled", false);
  LiveCameraConfig& cam = live.camera;
  cam.source = live.camera_enabled ? r.required<std::string>("ingest.live.camera.source")
                                   : r.optional<std::string>("ingest.live.camera.source", "");
  cam.width_px = r.optional<int>("ingest.live.camera.width_px", 0);
  cam.height_px = r.optional<int>("ingest.live.camera.height_px", 0);
  cam.fps = r.optional<double>("ingest.live.camera.fps", 0.0);
  const std::string encoding = r.optional<std::string>("ingest.live.camera.encoding", "jpeg");
  if (encoding == "jpeg") {
    cam.encoding = ImageEncoding::kJpeg;
  } else if (encoding == "bgr8") {
    cam.encoding = ImageEncoding::kBgr8;
  } else {
    r.reject("ingest.live.camera.encoding", "must be 'jpeg' or 'bgr8', not '" + encoding + "'");
  }
  cam.jpeg_quality = r.optional<int>("ingest.live.camera.jpeg_quality", 90);
  cam.latency_ns = ms_to_ns(r.optional<double>("ingest.live.camera.latency_ms", 0.0));
  cam.reopen_initial_s = r.optional<double>("ingest.live.camera.reopen_initial_s", 0.5);
  cam.reopen_max_s = r.optional<double>("ingest.live.camera.reopen_max_s", 10.0);
  if (live.camera_enabled) {
    const Status status = validate(cam);
    if (!status) r.reject("ingest.live.camera", status.message());
  }

  // Live radar and IMU (usvt datagrams over UDP).
  live.radar_enabled = r.optional<bool>("ingest.live.radar.enabled", false);
  live.radar.listen = load_listen(r, "ingest.live.radar", live.radar_enabled);
  live.radar.clock = load_clock(r, "ingest.live.radar");
  const int pending = r.optional<int>("ingest.live.radar.max_pending_scans", 4);
  if (pending < 1) r.reject("ingest.live.radar.max_pending_scans", "must be >= 1");
  live.radar.max_pending_scans = static_cast<std::size_t>(pending < 1 ? 1 : pending);
  live.imu_enabled = r.optional<bool>("ingest.live.imu.enabled", false);
  live.imu.listen = load_listen(r, "ingest.live.imu", live.imu_enabled);
  live.imu.clock = load_clock(r, "ingest.live.imu");

  // Live GPS (NMEA over serial or UDP).
  live.gps_enabled = r.optional<bool>("ingest.live.gps.enabled", false);
  const std::string transport = r.optional<std::string>("ingest.live.gps.transport", "serial");
  if (transport == "serial") {
    live.gps.transport = GpsTransport::kSerial;
  } else if (transport == "udp") {
    live.gps.transport = GpsTransport::kUdp;
  } else {
    r.reject("ingest.live.gps.transport", "must be 'serial' or 'udp', not '" + transport + "'");
  }
  live.gps.device = r.optional<std::string>("ingest.live.gps.device", "/dev/ttyUSB0");
  live.gps.baud = r.optional<int>("ingest.live.gps.baud", 9600);
  live.gps.listen =
      load_listen(r, "ingest.live.gps", live.gps_enabled && live.gps.transport == GpsTransport::kUdp);
  live.gps.clock = load_clock(r, "ingest.live.gps");
  live.gps.reopen_initial_s = r.optional<double>("ingest.live.gps.reopen_initial_s", 0.5);
  live.gps.reopen_max_s = r.optional<double>("ingest.live.gps.reopen_max_s", 10.0);
  if (!(live.gps.reopen_initial_s > 0.0) || live.gps.reopen_max_s < live.gps.reopen_initial_s) {
    r.reject("ingest.live.gps.reopen_initial_s", "need 0 < reopen_initial_s <= reopen_max_s");
  }
  const auto sentences =
      r.optional<std::vector<std::string>>("ingest.live.gps.sentences", {"GGA", "RMC", "VTG"});
  unsigned kinds = 0;
  for (const std::string& s : sentences) {
    if (s == "GGA") {
      kinds |= nmea::kGga;
    } else if (s == "RMC") {
      kinds |= nmea::kRmc;
    } else if (s == "VTG") {
      kinds |= nmea::kVtg;
    } else {
      r.reject("ingest.live.gps.sentences", "unknown sentence '" + s + "' (GGA, RMC, VTG)");
    }
  }
  if (kinds == 0) r.reject("ingest.live.gps.sentences", "needs at least one of GGA, RMC, VTG");
  live.gps.assembler.expected_kinds = kinds == 0 ? (nmea::kGga | nmea::kRmc | nmea::kVtg) : kinds;

  // ROS 2 topics (a sensor comes from one source: its device/UDP port or a ROS 2 topic).
  load_ros2_config(r, live.ros2);
  const auto one_source = [&r](bool device, bool ros2, const char* sensor) {
    if (device && ros2) {
      r.reject(std::string("ingest.live.ros2.") + sensor + ".enabled",
               std::string("ingest.live.") + sensor + " is enabled too; a sensor has one source");
    }
  };
  one_source(live.camera_enabled, live.ros2.camera.topic.enabled, "camera");
  one_source(live.radar_enabled, live.ros2.radar.topic.enabled, "radar");
  one_source(live.imu_enabled, live.ros2.imu.enabled, "imu");
  one_source(live.gps_enabled, live.ros2.gps.enabled, "gps");
  return c;
}

Expected<LiveSources> open_live_sources(const LiveConfig& config) {
  LiveSources sources;
  if (config.camera_enabled) {
    USVT_RETURN_IF_ERROR(validate(config.camera));
    sources.camera = std::make_unique<LiveCamera>(config.camera);
  }
  if (config.radar_enabled) {
    auto radar = UdpRadarSource::open(config.radar);
    if (!radar) return radar.status();
    sources.radar = std::move(*radar);
  }
  if (config.imu_enabled) {
    auto imu = UdpImuSource::open(config.imu);
    if (!imu) return imu.status();
    sources.imu = std::move(*imu);
  }
  if (config.gps_enabled) {
    auto gps = NmeaGpsSource::open(config.gps);
    if (!gps) return gps.status();
    sources.gps = std::move(*gps);
  }
  return sources;
}

Expected<IngestConfig> load_ingest_config_file(const std::string& path) {
  auto reader = config::ConfigReader::from_file(path);
  if (!reader) return reader.status();
  IngestConfig c = load_ingest_config(*reader);
  USVT_RETURN_IF_ERROR(reader->finish());
  return c;
}

}  // namespace usvt::ingest
