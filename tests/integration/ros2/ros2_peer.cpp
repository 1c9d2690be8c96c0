// Test peer of the ROS 2 interop test (ros2_interop.sh), in four modes:
//   publish DOMAIN CONFIG TOPIC TYPE FILE...   writes each file's CDR bytes (as an independent ROS 2 encoder
//                                              made them) on the ROS 2 topic, after its reader matched
//   dump DOMAIN CONFIG OUT_DIR TOPIC:TYPE...   prints "matched" once each topic has a writer, then writes the
//                                              first sample of each as OUT_DIR/<Type>.cdr (bytes as received)
//   tracks DOMAIN CONFIG                       publishes one known usvt TrackList and RadarClusters
//   ingest DOMAIN CONFIG RADAR CAMERA GPS IMU [COUNTER>=MIN...]
//                                              prints "matched", then what usvt-ingest publishes, until the
//                                              counts and the ingest health conditions are met
// TYPE is a ROS 2 name (sensor_msgs/msg/PointCloud2). Exit 0 on success, 1 on timeout, 2 on bad usage,
// 3 on a DDS failure. Every wait is on DDS events (matched status, data), with a deadline.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "usvt/common/log.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/dds/types.hpp"
#include "usvt/record/raw_cdr.hpp"
#include "usvt/ros2/dds.hpp"

namespace {

constexpr auto kTimeout = std::chrono::seconds(60);
using Clock = std::chrono::steady_clock;

const dds_topic_descriptor_t* descriptor(const std::string& ros_type) {
  static const std::map<std::string, const dds_topic_descriptor_t*> types = {
      {"sensor_msgs/msg/PointCloud2", &sensor_msgs_msg_dds__PointCloud2__desc},
      {"sensor_msgs/msg/Image", &sensor_msgs_msg_dds__Image__desc},
      {"sensor_msgs/msg/CompressedImage", &sensor_msgs_msg_dds__CompressedImage__desc},
      {"sensor_msgs/msg/NavSatFix", &sensor_msgs_msg_dds__NavSatFix__desc},
      {"sensor_msgs/msg/Imu", &sensor_msgs_msg_dds__Imu__desc},
      {"vision_msgs/msg/Detection2DArray", &vision_msgs_msg_dds__Detection2DArray__desc},
      {"usvt_msgs/msg/TrackArray", &usvt_msgs_msg_dds__TrackArray__desc},
      {"usvt_msgs/msg/ClusterArray", &usvt_msgs_msg_dds__ClusterArray__desc},
  };
  const auto it = types.find(ros_type);
  return it == types.end() ? nullptr : it->second;
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

dds_entity_t make_topic(dds_entity_t participant, const std::string& topic, const std::string& type) {
  const dds_topic_descriptor_t* desc = descriptor(type);
  if (desc == nullptr) {
    std::fprintf(stderr, "unknown type %s\n", type.c_str());
    return -1;
  }
  return dds_create_topic(participant, desc, topic.c_str(), nullptr, nullptr);
}

int publish(dds_entity_t participant, int argc, char** argv) {
  if (argc < 7) return 2;
  const dds_entity_t topic = make_topic(participant, argv[4], argv[5]);
  if (topic < 0) return 3;
  const auto qos = usvt::ros2::make_qos(true, usvt::ros2::kDefaultDepth, true);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos.get(), nullptr);
  if (writer < 0) return 3;
  if (!usvt::dds::wait_for_matched(writer, true, 1, kTimeout).is_ok()) {
    std::fprintf(stderr, "no reader on %s\n", argv[4]);
    return 1;
  }
  for (int i = 6; i < argc; ++i) {
    const std::vector<std::uint8_t> bytes = read_file(argv[i]);
    if (const auto s = usvt::record::write_raw_cdr(writer, bytes.data(), bytes.size()); !s.is_ok()) {
      std::fprintf(stderr, "%s: %s\n", argv[i], s.to_string().c_str());
      return 3;
    }
  }
  return dds_wait_for_acks(writer, DDS_SECS(10)) == DDS_RETCODE_OK ? 0 : 1;
}

int dump(dds_entity_t participant, int argc, char** argv) {
  if (argc < 6) return 2;
  const std::string out_dir = argv[4];
  struct Wanted {
    dds_entity_t reader;
    std::string type;
    bool done = false;
  };
  std::vector<Wanted> wanted;
  const auto qos = usvt::ros2::make_qos(true, usvt::ros2::kDefaultDepth, false);
  const dds_entity_t waitset = dds_create_waitset(participant);
  for (int i = 5; i < argc; ++i) {
    const std::string spec = argv[i];
    const auto colon = spec.find(':');
    if (colon == std::string::npos) return 2;
    const dds_entity_t topic = make_topic(participant, spec.substr(0, colon), spec.substr(colon + 1));
    if (topic < 0) return 3;
    const dds_entity_t reader = dds_create_reader(participant, topic, qos.get(), nullptr);
    if (reader < 0) return 3;
    const dds_entity_t condition = dds_create_readcondition(reader, DDS_ANY_STATE);
    if (condition < 0 || dds_waitset_attach(waitset, condition, 0) < 0) return 3;
    wanted.push_back({reader, spec.substr(spec.rfind('/') + 1)});
  }
  for (const Wanted& w : wanted)
    if (!usvt::dds::wait_for_matched(w.reader, false, 1, kTimeout).is_ok()) return 1;
  std::printf("matched\n");
  std::fflush(stdout);
  const auto deadline = Clock::now() + kTimeout;
  std::size_t done = 0;
  while (done < wanted.size() && Clock::now() < deadline) {
    if (dds_waitset_wait(waitset, nullptr, 0, DDS_SECS(1)) < 0) return 3;
    for (Wanted& w : wanted) {
      ddsi_serdata* serdata = nullptr;
      dds_sample_info_t info;
      if (w.done || dds_takecdr(w.reader, &serdata, 1, &info, 0) != 1) continue;
      std::vector<std::uint8_t> bytes(ddsi_serdata_size(serdata));
      ddsi_serdata_to_ser(serdata, 0, bytes.size(), bytes.data());
      ddsi_serdata_unref(serdata);
      if (!info.valid_data) continue;
      std::ofstream(out_dir + "/" + w.type + ".cdr", std::ios::binary)
          .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      w.done = true;
      ++done;
    }
  }
  return done == wanted.size() ? 0 : 1;
}

// The known samples the decode check (js/decode.mjs) expects.
int tracks(const usvt::dds::Participant& participant) {
  namespace topics = usvt::dds::topics;
  using usvt::dds::QosProfile;
  auto track_topic = usvt::dds::Topic<usvt_msg_TrackList>::create(participant, topics::kTracks);
  auto cluster_topic = usvt::dds::Topic<usvt_msg_RadarClusters>::create(participant, topics::kClusters);
  if (!track_topic || !cluster_topic) return 3;
  auto track_writer =
      usvt::dds::Writer<usvt_msg_TrackList>::create(participant, *track_topic, QosProfile::kReliable);
  auto cluster_writer =
      usvt::dds::Writer<usvt_msg_RadarClusters>::create(participant, *cluster_topic, QosProfile::kReliable);
  if (!track_writer || !cluster_writer) return 3;
  if (!track_writer->wait_for_readers(1, kTimeout).is_ok() ||
      !cluster_writer->wait_for_readers(1, kTimeout).is_ok())
    return 1;

  usvt_msg_Track t[2];
  std::memset(t, 0, sizeof(t));
  t[0].id = 7;
  t[0].class_id = 1;
  t[0].box = {100.0, 50.0, 40.0, 20.0};
  t[0].score = 0.875;
  t[0].state = usvt_msg_TRACK_TRACKED;
  t[0].radar_supported = true;
  t[0].hits = 12;
  t[0].range_m = 83.5;
  t[1].id = 12345678901ULL;
  t[1].class_id = 0;
  t[1].box = {600.5, 300.25, 200.0, 90.0};
  t[1].score = 0.5;
  t[1].state = usvt_msg_TRACK_LOST;
  t[1].world.valid = true;
  t[1].world.course_deg = 271.5;
  t[1].world.latitude_deg = 31.2304;
  usvt_msg_TrackList list;
  std::memset(&list, 0, sizeof(list));
  std::strcpy(list.header.sequence_name, "live");
  list.header.frame = 42;
  list.header.seq = 1;
  list.header.stamp_ns = 1700000000123456789LL;
  std::strcpy(list.tracker, "bytetrack");
  list.rcm = true;
  list.tracks._length = list.tracks._maximum = 2;
  list.tracks._buffer = t;

  usvt_msg_RadarCluster c;
  std::memset(&c, 0, sizeof(c));
  c.id = 3;
  c.centroid_x_m = 80.25;
  c.centroid_y_m = -4.5;
  c.point_count = 17;
  c.velocity_x_mps = 1.5;
  c.flags = usvt_msg_CLUSTER_VELOCITY_VALID;
  c.class_hint = -1;
  usvt_msg_RadarClusters clusters;
  std::memset(&clusters, 0, sizeof(clusters));
  std::strcpy(clusters.header.sequence_name, "live");
  clusters.header.frame = 42;
  clusters.header.stamp_ns = 1700000000123456789LL;
  clusters.input_points = 99;
  clusters.clusters._length = clusters.clusters._maximum = 1;
  clusters.clusters._buffer = &c;

  if (!track_writer->write(list).is_ok() || !cluster_writer->write(clusters).is_ok()) return 3;
  const bool acked = dds_wait_for_acks(track_writer->handle(), DDS_SECS(10)) == DDS_RETCODE_OK &&
                     dds_wait_for_acks(cluster_writer->handle(), DDS_SECS(10)) == DDS_RETCODE_OK;
  return acked ? 0 : 1;
}

struct Condition {
  std::string counter;
  std::uint64_t min = 0;
};

// What usvt-ingest publishes, as "key value" lines.
class IngestPrinter {
 public:
  void radar(const usvt_msg_RadarScan& m) {
    const std::string p = "radar" + std::to_string(radar_count++);
    std::printf("%s_stamp_ns %lld\n%s_points %u\n", p.c_str(), static_cast<long long>(m.header.stamp_ns),
                p.c_str(), m.points._length);
    for (std::uint32_t i = 0; i < m.points._length; ++i) {
      const usvt_msg_RadarPoint& q = m.points._buffer[i];
      std::printf("%s_point%u %.4f %.4f %.4f %.4f %.4f %.4f\n", p.c_str(), i, static_cast<double>(q.x_m),
                  static_cast<double>(q.y_m), static_cast<double>(q.z_m), static_cast<double>(q.doppler_mps),
                  static_cast<double>(q.power_db), static_cast<double>(q.range_m));
    }
  }
  void camera(const usvt_msg_CameraImage& m) {
    ++camera_count;
    std::printf("camera_stamp_ns %lld\ncamera_size %ux%u\ncamera_encoding %d\ncamera_bytes",
                static_cast<long long>(m.header.stamp_ns), m.width_px, m.height_px,
                static_cast<int>(m.encoding));
    for (std::uint32_t i = 0; i < m.data._length && i < 32; ++i)
      std::printf(" %u", m.data._buffer[i]);
    std::printf("\n");
  }
  void gps(const usvt_msg_GpsFix& m) {
    ++gps_count;
    std::printf("gps_stamp_ns %lld\ngps_position %.6f %.6f %.3f\ngps_valid %d\n",
                static_cast<long long>(m.header.stamp_ns), m.latitude_deg, m.longitude_deg, m.altitude_m,
                m.valid ? 1 : 0);
  }
  void imu(const usvt_msg_ImuSample& m) {
    ++imu_count;
    std::printf("imu_stamp_ns %lld\nimu_rates %.4f %.4f %.4f\nimu_heading_deg %.3f\n",
                static_cast<long long>(m.header.stamp_ns), m.angular_velocity_x_radps,
                m.angular_velocity_y_radps, m.angular_velocity_z_radps, m.yaw_deg);
  }
  std::uint64_t radar_count = 0, camera_count = 0, gps_count = 0, imu_count = 0;
};

int ingest(const usvt::dds::Participant& participant, int argc, char** argv) {
  if (argc < 8) return 2;
  const std::uint64_t want[4] = {std::strtoull(argv[4], nullptr, 10), std::strtoull(argv[5], nullptr, 10),
                                 std::strtoull(argv[6], nullptr, 10), std::strtoull(argv[7], nullptr, 10)};
  std::vector<Condition> conditions;
  for (int i = 8; i < argc; ++i) {
    const std::string text = argv[i];
    const auto at = text.find(">=");
    if (at == std::string::npos) return 2;
    conditions.push_back({text.substr(0, at), std::strtoull(text.c_str() + at + 2, nullptr, 10)});
  }
  namespace topics = usvt::dds::topics;
  using usvt::dds::QosProfile;
  auto radar =
      usvt::dds::make_input<usvt_msg_RadarScan>(participant, topics::kRadarScan, QosProfile::kLockstep);
  auto camera =
      usvt::dds::make_input<usvt_msg_CameraImage>(participant, topics::kCameraImage, QosProfile::kLockstep);
  auto gps = usvt::dds::make_input<usvt_msg_GpsFix>(participant, topics::kGpsFix, QosProfile::kLockstep);
  auto imu =
      usvt::dds::make_input<usvt_msg_ImuSample>(participant, topics::kImuSample, QosProfile::kLockstep);
  auto health =
      usvt::dds::make_input<usvt_msg_StageHealth>(participant, topics::kHealth, QosProfile::kReliable);
  if (!radar || !camera || !gps || !imu || !health) return 3;
  auto waitset = usvt::dds::WaitSet::create(participant);
  if (!waitset) return 3;
  const dds_entity_t readers[] = {radar->reader.handle(), camera->reader.handle(), gps->reader.handle(),
                                  imu->reader.handle(), health->reader.handle()};
  for (std::size_t i = 0; i < 5; ++i)
    if (!waitset->attach_reader(readers[i], static_cast<dds_attach_t>(i)).is_ok()) return 3;
  for (std::size_t i = 0; i < 4; ++i)
    if (!usvt::dds::wait_for_matched(readers[i], false, 1, kTimeout).is_ok()) return 1;
  std::printf("matched\n");
  std::fflush(stdout);

  usvt::runtime::Health own("ros2_peer");
  IngestPrinter out;
  std::map<std::string, std::uint64_t> counters;
  const auto met = [&] {
    if (out.radar_count < want[0] || out.camera_count < want[1] || out.gps_count < want[2] ||
        out.imu_count < want[3])
      return false;
    for (const Condition& c : conditions) {
      const auto it = counters.find(c.counter);
      if (it == counters.end() || it->second < c.min) return false;
    }
    return true;
  };
  const auto deadline = Clock::now() + kTimeout;
  bool done = false;
  while (!done && Clock::now() < deadline) {
    if (!waitset->wait(std::chrono::milliseconds(1000))) return 3;
    for (auto& s : usvt::dds::take_all(*radar, own))
      out.radar(s.get());
    for (auto& s : usvt::dds::take_all(*camera, own))
      out.camera(s.get());
    for (auto& s : usvt::dds::take_all(*gps, own))
      out.gps(s.get());
    for (auto& s : usvt::dds::take_all(*imu, own))
      out.imu(s.get());
    for (auto& s : usvt::dds::take_all(*health, own)) {
      if (std::string(s->stage) != "ingest") continue;
      for (std::uint32_t i = 0; i < s->counters._length; ++i)
        counters[s->counters._buffer[i].name] = s->counters._buffer[i].value;
    }
    done = met();
  }
  for (const Condition& c : conditions) {
    const auto it = counters.find(c.counter);
    std::printf("%s %s\n", c.counter.c_str(),
                it == counters.end() ? "missing" : std::to_string(it->second).c_str());
  }
  std::printf("%s\n", done ? "done" : "timeout");
  return done ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return 2;
  usvt::log::init("ros2_peer");
  const std::string mode = argv[1];
  auto participant =
      usvt::dds::Participant::create({static_cast<dds_domainid_t>(std::atoi(argv[2])), argv[3]});
  if (!participant) {
    std::fprintf(stderr, "%s\n", participant.status().to_string().c_str());
    return 3;
  }
  if (mode == "publish") return publish(participant->handle(), argc, argv);
  if (mode == "dump") return dump(participant->handle(), argc, argv);
  if (mode == "tracks") return tracks(*participant);
  if (mode == "ingest") return ingest(*participant, argc, argv);
  return 2;
}
