#include "usvt/ingest/live_sources.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "usvt/common/log.hpp"

namespace usvt::ingest {
namespace {

constexpr std::size_t kMaxUdpBytes = 65536;

void track_counter(std::optional<std::uint32_t>& last, std::uint32_t counter, std::uint64_t& gaps) {
  if (last) {
    const std::uint32_t expected = *last + 1U;
    const std::uint32_t missing = counter - expected;  // wraps; a restart or reorder shows as a huge number
    if (counter != expected && missing < 0x10000U) gaps += missing;
  }
  last = counter;
}

void add_datagram_counters(SourceHealth& health, const DatagramCounters& c) {
  health.counters.emplace_back("datagrams", c.datagrams);
  health.counters.emplace_back("malformed_datagrams", c.malformed);
  health.counters.emplace_back("wrong_type_datagrams", c.wrong_type);
  health.counters.emplace_back("datagram_gaps", c.gaps);
}

}  // namespace

// ---- radar ----

Expected<std::unique_ptr<UdpRadarSource>> UdpRadarSource::open(const UdpRadarConfig& config) {
  auto socket =
      UdpSocket::bind(config.listen.bind_address, config.listen.port, config.listen.receive_buffer_bytes);
  if (!socket) return socket.status();
  return std::unique_ptr<UdpRadarSource>(new UdpRadarSource(config, std::move(*socket)));
}

UdpRadarSource::UdpRadarSource(UdpRadarConfig config, UdpSocket socket)
    : config_(std::move(config)),
      socket_(std::move(socket)),
      reassembler_(config_.max_pending_scans),
      stamper_(config_.clock),
      buffer_(kMaxUdpBytes) {}

Expected<std::optional<RadarScan>> UdpRadarSource::next(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
  int wait_ms = timeout_ms;
  while (true) {
    auto got = socket_.receive(buffer_.data(), buffer_.size(), wait_ms);
    if (!got) return got.status();
    if (*got == 0) return std::optional<RadarScan>();
    const std::int64_t receive_ns = realtime_now_ns();
    ++counters_.datagrams;
    const DatagramParse parsed = parse_datagram(buffer_.data(), std::min(*got, buffer_.size()));
    if (!parsed.datagram) {
      ++counters_.malformed;
      usvt::log::get().warn("radar udp:{}: malformed datagram of {} bytes: {}", port(), *got,
                            to_string(*parsed.error));
    } else if (auto* part = std::get_if<RadarPart>(&parsed.datagram->body)) {
      track_counter(last_counter_, parsed.datagram->counter, counters_.gaps);
      if (auto scan = reassembler_.add(std::move(*part))) {
        scan->sequence = config_.sequence;
        scan->stamp_ns = stamper_.stamp(scan->stamp_ns, receive_ns);
        return std::optional<RadarScan>(std::move(*scan));
      }
    } else {
      ++counters_.wrong_type;
    }
    if (timeout_ms >= 0) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::optional<RadarScan>();
      wait_ms = static_cast<int>(left.count());
    }
  }
}

SourceHealth UdpRadarSource::health() const {
  SourceHealth health;
  health.name = "radar";
  const ReassemblyCounters& r = reassembler_.counters();
  health.samples = r.scans;
  health.errors = counters_.malformed + counters_.wrong_type + r.incomplete_scans + r.duplicate_parts +
                  r.inconsistent_parts;
  health.clock_offset_ns = stamper_.offset_estimate_ns();
  add_datagram_counters(health, counters_);
  health.counters.emplace_back("incomplete_scans", r.incomplete_scans);
  health.counters.emplace_back("duplicate_parts", r.duplicate_parts);
  health.counters.emplace_back("inconsistent_parts", r.inconsistent_parts);
  return health;
}

// ---- IMU ----

Expected<std::unique_ptr<UdpImuSource>> UdpImuSource::open(const UdpImuConfig& config) {
  auto socket =
      UdpSocket::bind(config.listen.bind_address, config.listen.port, config.listen.receive_buffer_bytes);
  if (!socket) return socket.status();
  return std::unique_ptr<UdpImuSource>(new UdpImuSource(config, std::move(*socket)));
}

UdpImuSource::UdpImuSource(UdpImuConfig config, UdpSocket socket)
    : config_(std::move(config)),
      socket_(std::move(socket)),
      stamper_(config_.clock),
      buffer_(kMaxUdpBytes) {}

Expected<std::optional<ImuSample>> UdpImuSource::next(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
  int wait_ms = timeout_ms;
  while (true) {
    auto got = socket_.receive(buffer_.data(), buffer_.size(), wait_ms);
    if (!got) return got.status();
    if (*got == 0) return std::optional<ImuSample>();
    const std::int64_t receive_ns = realtime_now_ns();
    ++counters_.datagrams;
    const DatagramParse parsed = parse_datagram(buffer_.data(), std::min(*got, buffer_.size()));
    if (!parsed.datagram) {
      ++counters_.malformed;
      usvt::log::get().warn("imu udp:{}: malformed datagram of {} bytes: {}", port(), *got,
                            to_string(*parsed.error));
    } else if (auto* imu = std::get_if<ImuDatagram>(&parsed.datagram->body)) {
      track_counter(last_counter_, parsed.datagram->counter, counters_.gaps);
      ImuSample sample = imu->sample;
      sample.stamp_ns = stamper_.stamp(sample.stamp_ns, receive_ns);
      ++samples_;
      return std::optional<ImuSample>(sample);
    } else {
      ++counters_.wrong_type;
    }
    if (timeout_ms >= 0) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::optional<ImuSample>();
      wait_ms = static_cast<int>(left.count());
    }
  }
}

SourceHealth UdpImuSource::health() const {
  SourceHealth health;
  health.name = "imu";
  health.samples = samples_;
  health.errors = counters_.malformed + counters_.wrong_type;
  health.clock_offset_ns = stamper_.offset_estimate_ns();
  add_datagram_counters(health, counters_);
  return health;
}

// ---- GPS ----

Expected<std::unique_ptr<NmeaGpsSource>> NmeaGpsSource::open(const NmeaGpsConfig& config) {
  auto source = std::unique_ptr<NmeaGpsSource>(new NmeaGpsSource(config));
  if (config.transport == GpsTransport::kUdp) {
    auto socket =
        UdpSocket::bind(config.listen.bind_address, config.listen.port, config.listen.receive_buffer_bytes);
    if (!socket) return socket.status();
    source->socket_ = std::move(*socket);
    source->stream_.set_source("gps udp:" + std::to_string(source->socket_->local_port()));
  } else {
    if (config.baud <= 0) return error(StatusCode::kInvalidArgument, "gps.baud must be > 0");
    source->stream_.set_source("gps " + config.device);
  }
  return source;
}

NmeaGpsSource::NmeaGpsSource(NmeaGpsConfig config)
    : config_(std::move(config)),
      assembler_(config_.assembler),
      stamper_(config_.clock),
      backoff_s_(config_.reopen_initial_s),
      buffer_(kMaxUdpBytes) {}

void NmeaGpsSource::take(std::string_view bytes, std::int64_t receive_ns) {
  stream_.feed(bytes, [&](const nmea::Sentence& sentence) {
    for (nmea::TimedFix& timed : assembler_.add(sentence, receive_ns, stream_.counters())) {
      timed.fix.stamp_ns = stamper_.stamp(timed.sensor_time_ns, receive_ns);
      ready_.push_back(timed.fix);
    }
  });
}

bool NmeaGpsSource::ensure_serial_open(int timeout_ms) {
  if (serial_) return true;
  const std::int64_t now = monotonic_now_ns();
  if (now < next_open_attempt_ns_) {
    const std::int64_t wait_ns =
        std::min<std::int64_t>(next_open_attempt_ns_ - now, timeout_ms * 1'000'000LL);
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::max<std::int64_t>(wait_ns, 0)));
    if (monotonic_now_ns() < next_open_attempt_ns_) return false;
  }
  auto port = SerialPort::open(config_.device, config_.baud);
  if (!port) {
    usvt::log::get().warn("gps: {} (retry in {:.1f} s)", port.status().to_string(), backoff_s_);
    next_open_attempt_ns_ = monotonic_now_ns() + static_cast<std::int64_t>(backoff_s_ * 1e9);
    backoff_s_ = std::min(backoff_s_ * 2.0, config_.reopen_max_s);
    return false;
  }
  serial_ = std::move(*port);
  if (ever_opened_) ++reconnects_;
  ever_opened_ = true;
  backoff_s_ = config_.reopen_initial_s;
  usvt::log::get().info("gps: opened {} at {} baud", config_.device, config_.baud);
  return true;
}

Expected<std::optional<GpsFix>> NmeaGpsSource::next(int timeout_ms) {
  if (ready_.empty()) {
    std::size_t got = 0;
    if (socket_) {
      auto received = socket_->receive(buffer_.data(), buffer_.size(), timeout_ms);
      if (!received) return received.status();
      got = std::min(*received, buffer_.size());
      if (got > 0) {
        take(std::string_view(reinterpret_cast<const char*>(buffer_.data()), got), realtime_now_ns());
        // A datagram holds whole sentences: end a last line that lacks its CR LF.
        take("\n", realtime_now_ns());
      }
    } else if (ensure_serial_open(timeout_ms)) {
      auto received = serial_->read(buffer_.data(), buffer_.size(), timeout_ms);
      if (!received) {
        usvt::log::get().warn("gps: {}: {}; reopening", config_.device, received.status().to_string());
        serial_.reset();
        ++disconnects_;
        next_open_attempt_ns_ = monotonic_now_ns() + static_cast<std::int64_t>(backoff_s_ * 1e9);
      } else if (*received > 0) {
        take(std::string_view(reinterpret_cast<const char*>(buffer_.data()), *received), realtime_now_ns());
      }
    }
  }
  if (ready_.empty()) return std::optional<GpsFix>();
  GpsFix fix = ready_.front();
  ready_.pop_front();
  ++samples_;
  return std::optional<GpsFix>(fix);
}

SourceHealth NmeaGpsSource::health() const {
  SourceHealth health;
  health.name = "gps";
  const nmea::NmeaCounters& c = stream_.counters();
  health.samples = samples_;
  health.errors = c.bad_checksum + c.malformed + c.overlong + c.incomplete_epochs;
  health.reconnects = reconnects_;
  health.clock_offset_ns = stamper_.offset_estimate_ns();
  health.counters = {{"nmea_lines", c.lines},
                     {"nmea_sentences", c.sentences},
                     {"nmea_bad_checksum", c.bad_checksum},
                     {"nmea_malformed", c.malformed},
                     {"nmea_unsupported", c.unsupported},
                     {"nmea_overlong", c.overlong},
                     {"gps_incomplete_epochs", c.incomplete_epochs},
                     {"gps_disconnects", disconnects_}};
  return health;
}

}  // namespace usvt::ingest
