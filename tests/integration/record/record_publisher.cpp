// Test peer for the recorder: publishes a latched calibration, then COUNT ticks at RATE_HZ of seeded radar
// scans (POINTS points, every 2nd tick when images are on), stage health (every 10th tick, two counters and
// one topic entry), track lists (every 2nd tick, kTracksPerList tracks with values derived from the tick,
// which js/check.mjs recomputes) and, when IMAGE_BYTES > 0, one camera image of that size per tick. Waits for
// a reader on every topic first and for acknowledgements at the end. Prints "published radar=.. health=..
// tracks=.. images=..". Usage: usvt_test_record_publisher DOMAIN CONFIG COUNT RATE_HZ POINTS IMAGE_BYTES
// [READERS] (READERS: how many readers each topic waits for, 1 by default).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "test_support.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/convert.hpp"

namespace {
template <typename T>
using WriterOf = usvt::dds::Writer<T>;

constexpr std::uint32_t kTracksPerList = 3;

// Waits until `count` readers of any kind matched `writer`: the tools under test (usvt-record, usvt-foxglove)
// are observers, which a stage's wait for its readers does not count.
bool wait_any_readers(dds_entity_t writer, std::uint32_t count, std::chrono::seconds timeout) {
  const dds_entity_t waitset = dds_create_waitset(dds_get_participant(writer));
  if (waitset < 0 || dds_set_status_mask(writer, DDS_PUBLICATION_MATCHED_STATUS) < 0 ||
      dds_waitset_attach(waitset, writer, 0) < 0)
    return false;
  const dds_time_t deadline = dds_time() + DDS_SECS(timeout.count());
  bool matched = false;
  for (;;) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) < 0) break;
    if ((matched = st.current_count >= count) || dds_time() >= deadline) break;
    dds_waitset_wait_until(waitset, nullptr, 0, deadline);  // woken by a match
  }
  (void)dds_delete(waitset);
  return matched;
}

// Track j of the list sent at tick i; js/check.mjs expects exactly these values.
usvt_msg_Track make_track(std::uint64_t i, std::uint32_t j) {
  usvt_msg_Track t{};
  t.id = 100 * i + j + 1;
  t.class_id = static_cast<std::int16_t>(j);
  t.box = {10.0 * j + 0.5, 20.25, 30.0 + static_cast<double>(i), 40.0};
  t.score = 0.5 + 0.125 * j;
  t.velocity_u_pxps = -1.5 * j;
  t.velocity_v_pxps = 0.25 * static_cast<double>(i);
  t.radar_velocity_x_mps = 2.0 + j;
  t.radar_velocity_y_mps = -0.75;
  t.state = static_cast<usvt_msg_TrackState>(j % 4);
  t.radar_supported = j % 2 == 0;
  t.age_frames = static_cast<std::uint32_t>(i);
  t.hits = j + 1;
  t.radar_position_valid = j != 1;
  t.range_m = 40.5 + j;
  t.bearing_deg = -2.25 * j;
  t.radar_x_m = 40.0 + j;
  t.radar_y_m = 0.5 * static_cast<double>(i);
  t.world = {j != 2, 100.5 + j, -20.25, 1.5,    -0.5 * j, 2.0 + j,          45.0 * j,
             2.5,    0.25,      10.0,   j == 0, 31.25,    121.5 + 0.125 * j};
  return t;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 7 && argc != 8) return 2;
  usvt::log::init("record_publisher");
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const auto count = std::strtoull(argv[3], nullptr, 10);
  const double rate_hz = std::atof(argv[4]);
  const auto points = std::strtoull(argv[5], nullptr, 10);
  const auto image_bytes = std::strtoull(argv[6], nullptr, 10);
  const bool images = image_bytes > 0;
  const auto readers = static_cast<std::uint32_t>(argc == 8 ? std::strtoul(argv[7], nullptr, 10) : 1);
  namespace d = usvt::dds;
  auto participant = d::Participant::create({domain, argv[2]});
  if (!participant) return 3;
  auto radar_topic = d::Topic<usvt_msg_RadarScan>::create(*participant, d::topics::kRadarScan);
  auto health_topic = d::Topic<usvt_msg_StageHealth>::create(*participant, d::topics::kHealth);
  auto calib_topic = d::Topic<usvt_msg_Calibration>::create(*participant, d::topics::kCalibration);
  auto tracks_topic = d::Topic<usvt_msg_TrackList>::create(*participant, d::topics::kTracks);
  auto image_topic = d::Topic<usvt_msg_CameraImage>::create(*participant, d::topics::kCameraImage);
  if (!radar_topic || !health_topic || !calib_topic || !tracks_topic || !image_topic) return 4;
  auto radar = WriterOf<usvt_msg_RadarScan>::create(*participant, *radar_topic, d::QosProfile::kReliable, 64);
  auto health =
      WriterOf<usvt_msg_StageHealth>::create(*participant, *health_topic, d::QosProfile::kReliable, 64);
  auto calib = WriterOf<usvt_msg_Calibration>::create(*participant, *calib_topic, d::QosProfile::kLatched);
  auto tracks =
      WriterOf<usvt_msg_TrackList>::create(*participant, *tracks_topic, d::QosProfile::kReliable, 64);
  std::optional<WriterOf<usvt_msg_CameraImage>> image;
  if (images) {
    auto w = WriterOf<usvt_msg_CameraImage>::create(*participant, *image_topic, d::QosProfile::kReliable, 64);
    if (!w) return 5;
    image.emplace(std::move(*w));
  }
  if (!radar || !health || !calib || !tracks) return 5;

  usvt::Calibration c;
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  c.camera_matrix = {1000, 0, 960, 0, 1000, 540, 0, 0, 1};
  c.radar_time_offset_ns = -25000000;
  usvt_msg_Calibration calib_msg{};
  d::to_message(c, "cam0", 7, calib_msg);
  if (!calib->write(calib_msg).is_ok()) return 6;

  const auto timeout = std::chrono::seconds(20);
  if (!wait_any_readers(radar->handle(), readers, timeout) ||
      !wait_any_readers(health->handle(), readers, timeout) ||
      !wait_any_readers(tracks->handle(), readers, timeout) ||
      !wait_any_readers(calib->handle(), readers, timeout) ||
      (image && !wait_any_readers(image->handle(), readers, timeout))) {
    return 7;
  }
  std::vector<std::uint8_t> jpeg(image_bytes);
  for (std::size_t i = 0; i < jpeg.size(); ++i)
    jpeg[i] = static_cast<std::uint8_t>(i * 31 + 7);
  unsigned long long n_radar = 0, n_health = 0, n_tracks = 0, n_images = 0;
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < count; ++i) {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                              period * static_cast<double>(i)));
    if (!images || i % 2 == 0) {
      const usvt::RadarScan scan = usvt::test::make_radar_scan(n_radar + 1, points);
      d::RadarScanMessage m;
      d::to_message(scan, {n_radar + 1, 0}, m);
      if (!radar->write(m.msg).is_ok()) return 8;
      ++n_radar;
    }
    if (i % 10 == 0) {
      usvt_msg_StageHealth h{};
      std::snprintf(h.stage, sizeof(h.stage), "publisher");
      std::snprintf(h.host, sizeof(h.host), "testhost");
      h.pid = 4242;
      h.state = usvt_msg_STAGE_RUNNING;
      h.processed = i;
      h.uptime_s = static_cast<double>(i) / rate_hz;
      std::snprintf(h.status, sizeof(h.status), "tick %llu", static_cast<unsigned long long>(i));
      usvt_msg_Counter counters[2]{};
      std::snprintf(counters[0].name, sizeof(counters[0].name), "ticks");
      counters[0].value = i;
      std::snprintf(counters[1].name, sizeof(counters[1].name), "scans");
      counters[1].value = n_radar;
      usvt_msg_TopicStats topic_stats{};
      std::snprintf(topic_stats.topic, sizeof(topic_stats.topic), "%s", d::topics::kRadarScan);
      topic_stats.received = i;
      topic_stats.lost = 1;
      topic_stats.late = 2;
      h.counters._buffer = counters;
      h.counters._length = h.counters._maximum = 2;
      h.topics._buffer = &topic_stats;
      h.topics._length = h.topics._maximum = 1;
      if (!health->write(h).is_ok()) return 8;
      ++n_health;
    }
    if (i % 2 == 0) {
      usvt_msg_TrackList t{};
      d::fill_header(t.header, "seq-tracks", static_cast<std::uint32_t>(i),
                     1700000000000000000LL + static_cast<std::int64_t>(i), {n_tracks + 1, 0});
      std::snprintf(t.tracker, sizeof(t.tracker), "bytetrack");
      usvt_msg_Track list[kTracksPerList];
      for (std::uint32_t j = 0; j < kTracksPerList; ++j)
        list[j] = make_track(i, j);
      t.tracks._buffer = list;
      t.tracks._length = t.tracks._maximum = kTracksPerList;
      if (!tracks->write(t).is_ok()) return 8;
      ++n_tracks;
    }
    if (image) {
      usvt_msg_CameraImage im{};
      d::fill_header(im.header, "seq-images", static_cast<std::uint32_t>(i),
                     1700000000000000000LL + static_cast<std::int64_t>(i), {n_images + 1, 0});
      std::snprintf(im.camera_id, sizeof(im.camera_id), "cam0");
      im.width_px = 1920;
      im.height_px = 1080;
      im.data._buffer = jpeg.data();
      im.data._length = static_cast<uint32_t>(jpeg.size());
      im.data._maximum = im.data._length;
      if (!image->write(im).is_ok()) return 8;
      ++n_images;
    }
  }
  for (const dds_entity_t w : {radar->handle(), health->handle(), tracks->handle()}) {
    if (dds_wait_for_acks(w, DDS_SECS(20)) != DDS_RETCODE_OK) return 9;
  }
  if (image && dds_wait_for_acks(image->handle(), DDS_SECS(20)) != DDS_RETCODE_OK) return 9;
  std::printf("published radar=%llu health=%llu tracks=%llu images=%llu\n", n_radar, n_health, n_tracks,
              n_images);
  std::fflush(stdout);
  return 0;
}
