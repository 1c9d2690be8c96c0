// Benchmark peer of run_dds_replay_bench.sh: one lockstep subscriber of everything usvt-ingest publishes in
// a replay. Takes camera frames, radar scans, GPS and IMU samples until the end-of-sequence marker and
// prints the counts, the camera frame rate between the first frame and the marker, and its own CPU time.
// Usage: usvt-bench-ingest-subscriber DOMAIN DDS_CONFIG [realtime]   (realtime: the live QoS profiles)
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "usvt/common/log.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/dds/types.hpp"

namespace {

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) return 2;
  const bool realtime = argc == 4 && std::string(argv[3]) == "realtime";
  usvt::log::init("bench_ingest_subscriber");
  auto participant =
      usvt::dds::Participant::create({static_cast<dds_domainid_t>(std::atoi(argv[1])), argv[2]});
  if (!participant) return 3;
  using usvt::dds::QosProfile;
  namespace topics = usvt::dds::topics;
  const QosProfile data = realtime ? QosProfile::kSensor : QosProfile::kLockstep;
  const QosProfile end = realtime ? QosProfile::kReliable : QosProfile::kLockstep;
  auto camera = usvt::dds::make_input<usvt_msg_CameraImage>(*participant, topics::kCameraImage, data);
  auto radar = usvt::dds::make_input<usvt_msg_RadarScan>(*participant, topics::kRadarScan, data);
  auto gps = usvt::dds::make_input<usvt_msg_GpsFix>(*participant, topics::kGpsFix, data);
  auto imu = usvt::dds::make_input<usvt_msg_ImuSample>(*participant, topics::kImuSample, data);
  auto eos = usvt::dds::make_input<usvt_msg_EndOfSequence>(*participant, topics::kEndOfSequence, end);
  auto info =
      usvt::dds::make_input<usvt_msg_SequenceInfo>(*participant, topics::kSequenceInfo, QosProfile::kLatched);
  if (!camera || !radar || !gps || !imu || !eos || !info) return 4;
  auto waitset = usvt::dds::WaitSet::create(*participant);
  if (!waitset) return 5;
  dds_attach_t id = 0;
  for (const dds_entity_t reader : {camera->reader.handle(), radar->reader.handle(), gps->reader.handle(),
                                    imu->reader.handle(), eos->reader.handle(), info->reader.handle()}) {
    if (!waitset->attach_reader(reader, id++).is_ok()) return 5;
  }

  usvt::runtime::Health health("bench_ingest_subscriber");
  std::uint64_t frames = 0, radar_scans = 0, gps_fixes = 0, imu_samples = 0, bytes = 0, bad_jpeg = 0;
  std::chrono::steady_clock::time_point first_frame{};
  bool ended = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  while (!ended && std::chrono::steady_clock::now() < deadline) {
    if (!waitset->wait(std::chrono::seconds(5))) return 5;
    for (auto& s : usvt::dds::take_all(*camera, health)) {
      const auto& m = s.get();
      if (frames++ == 0) first_frame = std::chrono::steady_clock::now();
      bytes += m.data._length;
      if (m.data._length < 2 || m.data._buffer[0] != 0xFF || m.data._buffer[1] != 0xD8) ++bad_jpeg;
    }
    radar_scans += usvt::dds::take_all(*radar, health).size();
    gps_fixes += usvt::dds::take_all(*gps, health).size();
    imu_samples += usvt::dds::take_all(*imu, health).size();
    (void)usvt::dds::take_all(*info, health);
    ended = !usvt::dds::take_all(*eos, health).empty();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - first_frame).count();
  std::printf(
      "frames %llu radar %llu gps %llu imu %llu bad_jpeg %llu seconds %.3f frames_per_s %.1f MB_per_s %.1f "
      "subscriber_cpu_s %.3f %s\n",
      static_cast<unsigned long long>(frames), static_cast<unsigned long long>(radar_scans),
      static_cast<unsigned long long>(gps_fixes), static_cast<unsigned long long>(imu_samples),
      static_cast<unsigned long long>(bad_jpeg), seconds, frames > 1 ? frames / seconds : 0.0,
      frames > 1 ? 1e-6 * static_cast<double>(bytes) / seconds : 0.0, cpu_seconds(),
      ended ? "ended" : "timeout");
  return ended ? 0 : 1;
}
