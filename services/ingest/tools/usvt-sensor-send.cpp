// usvt-sensor-send: streams one dataset sequence's radar scans and IMU samples (usvt datagrams) and GPS fixes
// (NMEA GGA/RMC/VTG) to UDP ports, paced like the recording, so the live path of usvt-ingest runs on real
// sockets.
//
//   usvt-sensor-send --dataset ROOT --seq NAME --radar-port 5601 --imu-port 5602 --gps-port 5603 [--rate 1]
//   --rate 0 sends as fast as possible; --loop repeats the sequence (stamps keep increasing).

#include <atomic>
#include <csignal>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/ingest/replay_clock.hpp"
#include "usvt/ingest/replay_source.hpp"
#include "usvt/ingest/sensor_sender.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace {

std::atomic<bool> g_stop{false};
usvt::ingest::ReplayClock* g_clock = nullptr;

void on_stop(int /*signal*/) {
  g_stop.store(true);
}
void on_toggle(int /*signal*/) {
  if (g_clock != nullptr) g_clock->request_toggle_pause();
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-sensor-send")) return 0;
  CLI::App app{"Streams a dataset sequence's radar, IMU and GPS to UDP ports (usvt datagrams and NMEA)"};
  std::string root;
  std::string sequence;
  std::string host = "127.0.0.1";
  int radar_port = 0;
  int imu_port = 0;
  int gps_port = 0;
  double rate = 1.0;
  double start_offset_s = 0.0;
  double duration_s = 0.0;
  bool loop = false;
  bool receive_time = false;
  std::size_t max_datagram = usvt::ingest::kDefaultMaxDatagramBytes;
  std::string log_level = "info";
  app.add_option("--dataset", root, "dataset root (images/, radar/, gps/, imu/)")->required();
  app.add_option("--seq", sequence, "sequence name")->required();
  app.add_option("--host", host, "destination IPv4 address");
  app.add_option("--radar-port", radar_port, "UDP port for radar datagrams (0: do not send)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--imu-port", imu_port, "UDP port for IMU datagrams (0: do not send)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--gps-port", gps_port, "UDP port for NMEA sentences (0: do not send)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--rate", rate, "replay rate factor; 0: as fast as possible")->check(CLI::NonNegativeNumber);
  app.add_option("--start-offset", start_offset_s, "skip this many seconds from the start")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--duration", duration_s, "send this many seconds (0: to the end)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--loop", loop, "repeat the sequence until interrupted");
  app.add_flag("--receive-time", receive_time,
               "send stamp 0 in radar/IMU datagrams (receiver stamps on receipt)");
  app.add_option("--max-datagram", max_datagram, "largest radar datagram [bytes]")
      ->check(CLI::Range(100, 65507));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  CLI11_PARSE(app, argc, argv);

  auto& logger = *usvt::log::init("usvt-sensor-send", log_level);
  if (radar_port == 0 && imu_port == 0 && gps_port == 0) {
    logger.error("nothing to send: give at least one of --radar-port, --imu-port, --gps-port");
    return usvt::runtime::kExitUsage;
  }

  usvt::ingest::ReplayOptions options;
  options.streams.camera = false;
  options.streams.radar = radar_port != 0;
  options.streams.imu = imu_port != 0;
  options.streams.gps = gps_port != 0;
  options.start_offset_s = start_offset_s;
  options.duration_s = duration_s;
  options.passes = loop ? 0U : 1U;
  auto source = usvt::ingest::ReplaySource::open(root, sequence, options);
  if (!source) {
    logger.error("{}", source.status().to_string());
    return usvt::runtime::kExitFailure;
  }

  usvt::ingest::SenderTargets targets;
  targets.host = host;
  targets.radar_port = static_cast<std::uint16_t>(radar_port);
  targets.imu_port = static_cast<std::uint16_t>(imu_port);
  targets.gps_port = static_cast<std::uint16_t>(gps_port);
  targets.send_sensor_time = !receive_time;
  targets.max_datagram_bytes = max_datagram;
  auto sender = usvt::ingest::SensorSender::open(targets);
  if (!sender) {
    logger.error("{}", sender.status().to_string());
    return usvt::runtime::kExitFailure;
  }

  usvt::ingest::ReplayClockConfig clock_config;
  clock_config.mode = rate > 0.0 ? usvt::ingest::PacingMode::kRealTime : usvt::ingest::PacingMode::kLockstep;
  clock_config.rate = rate > 0.0 ? rate : 1.0;
  usvt::ingest::ReplayClock clock(clock_config);
  usvt::ingest::Pacer pacer(clock);
  g_clock = &clock;
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::signal(SIGUSR1, on_toggle);

  int exit_code = 0;
  while (!g_stop.load()) {
    auto event = (*source)->next();
    if (!event) break;
    if (std::holds_alternative<usvt::ingest::EndOfSequence>(*event)) continue;
    if (!pacer.wait_until_due(usvt::ingest::stamp_of(*event), g_stop)) break;
    const usvt::Status status = sender->send(*event);
    if (!status) logger.warn("{}", status.to_string());
  }
  g_clock = nullptr;
  const auto& c = sender->counters();
  const auto r = (*source)->counters();
  std::printf(
      "sent %llu radar scans (%llu datagrams), %llu IMU samples, %llu GPS fixes; %llu send errors; "
      "skipped input: %llu missing files, %llu bad files, %llu bad rows, %llu out of order\n",
      static_cast<unsigned long long>(c.radar_scans), static_cast<unsigned long long>(c.radar_datagrams),
      static_cast<unsigned long long>(c.imu_samples), static_cast<unsigned long long>(c.gps_fixes),
      static_cast<unsigned long long>(c.send_errors), static_cast<unsigned long long>(r.missing_files),
      static_cast<unsigned long long>(r.bad_files), static_cast<unsigned long long>(r.bad_rows),
      static_cast<unsigned long long>(r.out_of_order));
  if (c.send_errors > 0) exit_code = 1;
  return exit_code;
}
