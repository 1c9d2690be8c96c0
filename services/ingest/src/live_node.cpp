#include "live_node.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "usvt/common/log.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "writers.hpp"

namespace usvt::ingest_node {
namespace {

constexpr int kPollMs = 100;                         // a source thread sees a stop within this
constexpr std::int64_t kHealthCopyNs = 100'000'000;  // source counters copied into stage health this often
constexpr const char* kLiveSequence = "live";

// Detail counters get the source's name as prefix unless they carry it already ("gps_disconnects").
std::string counter_name(const std::string& source, const std::string& counter) {
  const std::string prefix = source + "_";
  return counter.compare(0, prefix.size(), prefix) == 0 ? counter : prefix + counter;
}

// A source's counters into the stage health: <name>_received, _bad, _reopened, the clock offset estimate
// (receive - sensor, magnitude in us; _sensor_clock_ahead = 1 when negative) and the details.
void copy_health(runtime::Health& health, const ingest::SourceHealth& source) {
  health.set(source.name + "_received", source.samples);
  health.set(source.name + "_bad", source.errors);
  health.set(source.name + "_reopened", source.reconnects);
  if (source.clock_offset_ns) {
    const std::int64_t offset = *source.clock_offset_ns;
    health.set(source.name + "_clock_offset_us", static_cast<std::uint64_t>(std::llabs(offset) / 1000));
    health.set(source.name + "_sensor_clock_ahead", offset < 0 ? 1U : 0U);
  }
  for (const auto& [name, value] : source.counters)
    health.set(counter_name(source.name, name), value);
}

std::uint64_t latency_us(std::int64_t latency_ns) {
  return static_cast<std::uint64_t>(latency_ns / 1000);
}

class LiveRunner {
 public:
  LiveRunner(dds::Node& node, Writers& writers) : node_(node), writers_(writers) {}

  // One source's loop: next() with a short timeout, publish, copy health; a source that cannot continue
  // stops the process (exit code 5).
  template <typename Next, typename Publish, typename HealthOf>
  void loop(const std::string& name, Next next, Publish publish, HealthOf health_of) {
    auto& logger = log::get();
    std::int64_t last_copy_ns = 0;
    while (!node_.service().stop_requested()) {
      auto sample = next(kPollMs);
      if (!sample) {
        logger.error("{}: {}: source cannot continue; stopping", name, sample.status().to_string());
        exit_code_.store(5);
        node_.service().request_stop();
        break;
      }
      if (sample->has_value()) {
        const Status status = publish(**sample);
        if (!status.is_ok()) {
          if (status.code() == StatusCode::kCancelled) break;
          logger.error("{}: {}", name, status.to_string());
          node_.health().add_error();
        }
      }
      const std::int64_t now = runtime::monotonic_ns();
      if (now - last_copy_ns >= kHealthCopyNs) {
        copy_health(node_.health(), health_of());
        last_copy_ns = now;
      }
    }
    copy_health(node_.health(), health_of());
  }

  Status publish(const CameraFrame& frame) {
    usvt_msg_CameraImage msg;
    dds::to_message(frame, {++camera_seq_, runtime::wall_time_ns()}, msg);
    const Status status = writers_.camera.write(msg, node_.cancel_flag());
    if (status.is_ok()) {
      node_.health().add_processed();
      camera_published_.fetch_add(1);
    }
    return status;
  }
  Status publish(const RadarScan& scan) {
    dds::to_message(scan, {++radar_seq_, runtime::wall_time_ns()}, radar_message_);
    const Status status = writers_.radar.write(radar_message_.msg, node_.cancel_flag());
    if (status.is_ok()) radar_published_.fetch_add(1);
    return status;
  }
  Status publish(const GpsFix& fix) {
    usvt_msg_GpsFix msg;
    dds::to_message(fix, kLiveSequence, {++gps_seq_, runtime::wall_time_ns()}, msg);
    const Status status = writers_.gps.write(msg, node_.cancel_flag());
    if (status.is_ok()) gps_published_.fetch_add(1);
    return status;
  }
  Status publish(const ImuSample& imu) {
    usvt_msg_ImuSample msg;
    dds::to_message(imu, kLiveSequence, {++imu_seq_, runtime::wall_time_ns()}, msg);
    const Status status = writers_.imu.write(msg, node_.cancel_flag());
    if (status.is_ok()) imu_published_.fetch_add(1);
    return status;
  }

  [[nodiscard]] std::string summary() const {
    return "camera " + std::to_string(camera_published_.load()) + ", radar " +
           std::to_string(radar_published_.load()) + ", gps " + std::to_string(gps_published_.load()) +
           ", imu " + std::to_string(imu_published_.load());
  }
  [[nodiscard]] int exit_code() const { return exit_code_.load(); }

 private:
  dds::Node& node_;
  Writers& writers_;
  // Each seq counter and the radar message buffer belong to one source thread.
  std::uint64_t camera_seq_ = 0, radar_seq_ = 0, gps_seq_ = 0, imu_seq_ = 0;
  dds::RadarScanMessage radar_message_;
  std::atomic<std::uint64_t> camera_published_{0}, radar_published_{0}, gps_published_{0}, imu_published_{0};
  std::atomic<int> exit_code_{0};
};

}  // namespace

int run_live(dds::Node& node, const ingest::LiveConfig& config, ingest::LiveSources sources,
             const LiveReaderWaits& waits, bool quiet) {
  auto& logger = log::get();
  auto& service = node.service();
  auto writers = make_writers(node);
  if (!writers) {
    logger.error("{}", writers.status().to_string());
    return usvt::runtime::kExitDdsSetup;
  }

  usvt_msg_SequenceInfo info{};
  dds::copy_string(info.sequence_name, kLiveSequence);
  info.frame_rate_hz = config.camera.fps;
  info.image_width_px = static_cast<uint32_t>(config.camera.width_px > 0 ? config.camera.width_px : 0);
  info.image_height_px = static_cast<uint32_t>(config.camera.height_px > 0 ? config.camera.height_px : 0);
  info.has_radar = sources.radar != nullptr;
  info.has_gps = sources.gps != nullptr;
  info.has_imu = sources.imu != nullptr;
  info.lockstep = node.options().lockstep;
  info.first_stamp_ns = runtime::wall_time_ns();
  if (const Status s = writers->info.write(info); !s.is_ok()) {
    logger.error("{}", s.to_string());
    return usvt::runtime::kExitDdsSetup;
  }

  const auto wait = [&](auto& writer, unsigned count, bool needed) {
    if (!needed || count == 0) return true;
    const Status s = writer.wait_for_readers(count, waits.timeout, node.cancel_flag());
    if (!s.is_ok()) logger.error("{}: {}", writer.topic_name(), s.to_string());
    return s.is_ok();
  };
  if (!wait(writers->camera, waits.camera, sources.camera != nullptr) ||
      !wait(writers->radar, waits.radar, sources.radar != nullptr) ||
      !wait(writers->gps, waits.nav, sources.gps != nullptr) ||
      !wait(writers->imu, waits.nav, sources.imu != nullptr)) {
    return service.stop_requested() ? usvt::runtime::kExitOk : usvt::runtime::kExitDdsFailure;
  }

  // Receive-time stamping subtracts these; reported so a consumer sees what was assumed.
  auto& health = node.health();
  if (sources.camera) health.set("camera_latency_us", latency_us(config.camera.latency_ns));
  if (sources.radar) health.set("radar_latency_us", latency_us(config.radar.clock.latency_ns));
  if (sources.imu) health.set("imu_latency_us", latency_us(config.imu.clock.latency_ns));
  if (sources.gps) health.set("gps_latency_us", latency_us(config.gps.clock.latency_ns));

  LiveRunner runner(node, *writers);
  std::vector<std::thread> threads;
  if (auto* camera = sources.camera.get()) {
    // A video file is read as fast as VideoCapture decodes; pace it at the configured fps like a camera.
    const bool pace =
        config.camera_enabled &&
        ingest::classify_camera_source(config.camera.source) == ingest::CameraSourceKind::kFile &&
        config.camera.fps > 0.0;
    const auto period =
        std::chrono::nanoseconds(static_cast<std::int64_t>(pace ? 1e9 / config.camera.fps : 0));
    threads.emplace_back([&runner, &service, camera, pace, period] {
      auto due = std::chrono::steady_clock::now();
      runner.loop(
          "camera",
          [&](int timeout_ms) {
            if (pace) {
              const auto now = std::chrono::steady_clock::now();
              if (now < due) {
                const auto until_due = std::chrono::duration_cast<std::chrono::milliseconds>(due - now) +
                                       std::chrono::milliseconds(1);
                if (service.wait_for_stop(until_due)) {
                  return Expected<std::optional<CameraFrame>>(std::optional<CameraFrame>());
                }
              } else if (now - due > period) {
                due = now;  // fell behind (e.g. a reopen): re-anchor instead of bursting
              }
              due += period;
            }
            return camera->next(timeout_ms);
          },
          [&](const CameraFrame& frame) { return runner.publish(frame); },
          [camera] { return camera->health(); });
    });
  }
  if (auto* radar = sources.radar.get()) {
    threads.emplace_back([&runner, radar] {
      runner.loop(
          "radar", [radar](int timeout_ms) { return radar->next(timeout_ms); },
          [&](const RadarScan& scan) { return runner.publish(scan); }, [radar] { return radar->health(); });
    });
  }
  if (auto* imu = sources.imu.get()) {
    threads.emplace_back([&runner, imu] {
      runner.loop(
          "imu", [imu](int timeout_ms) { return imu->next(timeout_ms); },
          [&](const ImuSample& sample) { return runner.publish(sample); }, [imu] { return imu->health(); });
    });
  }
  if (auto* gps = sources.gps.get()) {
    threads.emplace_back([&runner, gps] {
      runner.loop(
          "gps", [gps](int timeout_ms) { return gps->next(timeout_ms); },
          [&](const GpsFix& fix) { return runner.publish(fix); }, [gps] { return gps->health(); });
    });
  }
  service.ready("live: " + std::to_string(threads.size()) + " sources");
  logger.info("live: {} sources running", threads.size());

  while (!service.wait_for_stop(std::chrono::milliseconds(1000))) {
    service.heartbeat();
    const std::string line = runner.summary();
    service.status("live: " + line);
    if (!quiet) std::fprintf(stderr, "\rlive: %s", line.c_str());
  }
  if (!quiet) std::fprintf(stderr, "\n");
  for (std::thread& t : threads)
    t.join();
  for (dds_entity_t w :
       {writers->camera.handle(), writers->radar.handle(), writers->gps.handle(), writers->imu.handle()}) {
    (void)dds_wait_for_acks(w, DDS_SECS(2));
  }
  logger.info("live: published {}", runner.summary());
  return runner.exit_code();
}

}  // namespace usvt::ingest_node
