// Test peer of the live-ingest test: subscribes to the four sensor topics (lockstep QoS) and to usvt/health,
// prints "matched" once every sensor reader has a writer, then waits on data until at least the requested
// number of samples arrived on each topic and the ingest's health shows every COUNTER>=MIN condition. Prints
// what it received as "key value" lines: counts, fields of the first sample of each topic, the health
// counters named in the conditions. Exit 0 when all conditions were met, 1 on timeout.
// Usage: usvt_test_ingest_live_subscriber DOMAIN DDS_CONFIG CAMERA RADAR IMU GPS [COUNTER>=MIN ...]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "usvt/common/log.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/dds/types.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kTimeout = std::chrono::seconds(60);

struct Condition {
  std::string counter;
  std::uint64_t min = 0;
};

void print(const char* key, const std::string& value) {
  std::printf("%s %s\n", key, value.c_str());
}
void print(const char* key, double value) {
  std::printf("%s %.9g\n", key, value);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) return 2;
  usvt::log::init("ingest_live_subscriber");
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const std::uint64_t want_camera = std::strtoull(argv[3], nullptr, 10);
  const std::uint64_t want_radar = std::strtoull(argv[4], nullptr, 10);
  const std::uint64_t want_imu = std::strtoull(argv[5], nullptr, 10);
  const std::uint64_t want_gps = std::strtoull(argv[6], nullptr, 10);
  std::vector<Condition> conditions;
  for (int i = 7; i < argc; ++i) {
    const std::string text = argv[i];
    const auto at = text.find(">=");
    if (at == std::string::npos) return 2;
    conditions.push_back({text.substr(0, at), std::strtoull(text.c_str() + at + 2, nullptr, 10)});
  }

  auto participant = usvt::dds::Participant::create({domain, argv[2]});
  if (!participant) return 3;
  using usvt::dds::QosProfile;
  namespace topics = usvt::dds::topics;
  auto camera =
      usvt::dds::make_input<usvt_msg_CameraImage>(*participant, topics::kCameraImage, QosProfile::kLockstep);
  auto radar =
      usvt::dds::make_input<usvt_msg_RadarScan>(*participant, topics::kRadarScan, QosProfile::kLockstep);
  auto imu =
      usvt::dds::make_input<usvt_msg_ImuSample>(*participant, topics::kImuSample, QosProfile::kLockstep);
  auto gps = usvt::dds::make_input<usvt_msg_GpsFix>(*participant, topics::kGpsFix, QosProfile::kLockstep);
  auto health =
      usvt::dds::make_input<usvt_msg_StageHealth>(*participant, topics::kHealth, QosProfile::kReliable);
  if (!camera || !radar || !imu || !gps || !health) return 4;
  auto waitset = usvt::dds::WaitSet::create(*participant);
  if (!waitset) return 5;
  const dds_entity_t readers[] = {camera->reader.handle(), radar->reader.handle(), imu->reader.handle(),
                                  gps->reader.handle(), health->reader.handle()};
  for (std::size_t i = 0; i < 5; ++i)
    if (!waitset->attach_reader(readers[i], static_cast<dds_attach_t>(i)).is_ok()) return 5;

  for (const dds_entity_t reader : {readers[0], readers[1], readers[2], readers[3]}) {
    if (usvt::dds::wait_for_matched(reader, false, 1, std::chrono::seconds(30), nullptr).is_ok()) continue;
    std::printf("unmatched %d\n", reader);
    return 6;
  }
  std::printf("matched\n");
  std::fflush(stdout);

  usvt::runtime::Health own("ingest_live_subscriber");
  std::uint64_t n_camera = 0, n_radar = 0, n_imu = 0, n_gps = 0;
  std::map<std::string, std::uint64_t> counters;
  std::map<std::string, std::string> first;  // key -> value of the first samples
  const auto met = [&] {
    if (n_camera < want_camera || n_radar < want_radar || n_imu < want_imu || n_gps < want_gps) return false;
    for (const Condition& c : conditions) {
      const auto it = counters.find(c.counter);
      if (it == counters.end() || it->second < c.min) return false;
    }
    return true;
  };
  const auto deadline = Clock::now() + kTimeout;
  bool done = false;
  while (!done && Clock::now() < deadline) {
    auto woke = waitset->wait(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()));
    if (!woke) return 5;
    for (auto& s : usvt::dds::take_all(*camera, own)) {
      const auto& m = s.get();
      if (n_camera++ == 0) {
        print("camera_width", m.width_px);
        print("camera_height", m.height_px);
        print("camera_encoding", m.encoding);
        print("camera_jpeg_soi",
              m.data._length >= 2 && m.data._buffer[0] == 0xFF && m.data._buffer[1] == 0xD8);
        print("camera_sequence", std::string(m.header.sequence_name));
        print("camera_seq", static_cast<double>(m.header.seq));
      }
    }
    for (auto& s : usvt::dds::take_all(*radar, own)) {
      const auto& m = s.get();
      if (n_radar++ == 0) {
        print("radar_stamp_ns", std::to_string(m.header.stamp_ns));
        print("radar_frame", m.header.frame);
        print("radar_points", m.points._length);
        if (m.points._length > 0) {
          print("radar_point0_range_m", m.points._buffer[0].range_m);
          print("radar_point0_x_m", m.points._buffer[0].x_m);
        }
      }
    }
    for (auto& s : usvt::dds::take_all(*imu, own)) {
      const auto& m = s.get();
      if (n_imu++ == 0) {
        print("imu_stamp_ns", std::to_string(m.header.stamp_ns));
        print("imu_pitch_deg", m.pitch_deg);
        print("imu_yaw_deg", m.yaw_deg);
      }
    }
    for (auto& s : usvt::dds::take_all(*gps, own)) {
      const auto& m = s.get();
      if (n_gps++ == 0) {
        print("gps_stamp_ns", std::to_string(m.header.stamp_ns));
        print("gps_latitude_deg", m.latitude_deg);
        print("gps_longitude_deg", m.longitude_deg);
      }
    }
    for (auto& s : usvt::dds::take_all(*health, own)) {
      const auto& m = s.get();
      if (std::string(m.stage) != "ingest") continue;
      for (std::uint32_t i = 0; i < m.counters._length; ++i)
        counters[m.counters._buffer[i].name] = m.counters._buffer[i].value;
    }
    done = met();
  }
  print("camera_count", static_cast<double>(n_camera));
  print("radar_count", static_cast<double>(n_radar));
  print("imu_count", static_cast<double>(n_imu));
  print("gps_count", static_cast<double>(n_gps));
  for (const Condition& c : conditions) {
    const auto it = counters.find(c.counter);
    print(c.counter.c_str(), it == counters.end() ? std::string("missing") : std::to_string(it->second));
  }
  std::printf("%s\n", done ? "done" : "timeout");
  return done ? 0 : 1;
}
