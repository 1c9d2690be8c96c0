#include <catch2/catch.hpp>

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "sequence_fixture.hpp"
#include "usvt/ingest/live_camera.hpp"
#include "usvt/ingest/live_sources.hpp"
#include "usvt/ingest/nmea.hpp"
#include "usvt/ingest/replay_source.hpp"
#include "usvt/ingest/sensor_sender.hpp"

namespace fixture = usvt::ingest::testing;
using usvt::ingest::ReplaySource;

namespace {

constexpr int kDrainTimeoutMs = 200;  // after everything was sent: no more data means done

struct Receivers {
  std::unique_ptr<usvt::ingest::UdpRadarSource> radar;
  std::unique_ptr<usvt::ingest::UdpImuSource> imu;
  std::unique_ptr<usvt::ingest::NmeaGpsSource> gps;
};

Receivers open_receivers() {
  Receivers r;
  usvt::ingest::UdpRadarConfig radar;
  radar.listen.bind_address = "127.0.0.1";
  auto radar_source = usvt::ingest::UdpRadarSource::open(radar);
  REQUIRE(radar_source);
  r.radar = std::move(*radar_source);
  usvt::ingest::UdpImuConfig imu;
  imu.listen.bind_address = "127.0.0.1";
  auto imu_source = usvt::ingest::UdpImuSource::open(imu);
  REQUIRE(imu_source);
  r.imu = std::move(*imu_source);
  usvt::ingest::NmeaGpsConfig gps;
  gps.transport = usvt::ingest::GpsTransport::kUdp;
  gps.listen.bind_address = "127.0.0.1";
  auto gps_source = usvt::ingest::NmeaGpsSource::open(gps);
  REQUIRE(gps_source);
  r.gps = std::move(*gps_source);
  return r;
}

template <typename Source, typename T>
std::vector<T> drain(Source& source) {
  std::vector<T> out;
  while (true) {
    auto got = source.next(kDrainTimeoutMs);
    REQUIRE(got);
    if (!*got) return out;
    out.push_back(std::move(**got));
  }
}

void check_received(const fixture::WrittenSequence& seq, Receivers& r) {
  const auto scans = drain<usvt::ingest::UdpRadarSource, usvt::RadarScan>(*r.radar);
  const auto imu = drain<usvt::ingest::UdpImuSource, usvt::ImuSample>(*r.imu);
  const auto gps = drain<usvt::ingest::NmeaGpsSource, usvt::GpsFix>(*r.gps);
  REQUIRE(scans.size() == seq.radar.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    CHECK(scans[i].stamp_ns == seq.radar[i].stamp_ns);
    CHECK(scans[i].frame == seq.radar[i].frame);
    REQUIRE(scans[i].points.size() == seq.radar[i].points.size());
    CHECK(scans[i].points[2].range_m == seq.radar[i].points[2].range_m);
    CHECK(scans[i].points[4].power_db == seq.radar[i].points[4].power_db);
  }
  REQUIRE(imu.size() == seq.imu.size());
  for (std::size_t i = 0; i < imu.size(); ++i) {
    CHECK(imu[i].stamp_ns == seq.imu[i].stamp_ns);
    CHECK(imu[i].roll_deg == Approx(seq.imu[i].roll_deg));
  }
  REQUIRE(gps.size() == seq.gps.size());
  for (std::size_t i = 0; i < gps.size(); ++i) {
    CHECK(gps[i].stamp_ns == seq.gps[i].stamp_ns);  // NMEA time to the ms; the fixture's stamps are whole ms
    CHECK(gps[i].latitude_deg == Approx(seq.gps[i].latitude_deg).margin(1e-8));
    CHECK(gps[i].longitude_deg == Approx(seq.gps[i].longitude_deg).margin(1e-8));
    CHECK(gps[i].satellites == seq.gps[i].satellites);
  }
  CHECK(r.radar->health().errors == 0);
  CHECK(r.gps->health().errors == 0);
  CHECK(r.radar->health().clock_offset_ns.has_value());
}

}  // namespace

TEST_CASE("radar, IMU and GPS round-trip through the sensor sender over loopback UDP", "[ingest][live]") {
  const auto seq = fixture::write_sequence(fixture::fresh_dir("udp_roundtrip"), {});
  Receivers r = open_receivers();
  usvt::ingest::SenderTargets targets;
  targets.radar_port = r.radar->port();
  targets.imu_port = r.imu->port();
  targets.gps_port = r.gps->port();
  targets.max_datagram_bytes = 200;  // 5 points need 3 parts: exercises reassembly
  auto sender = usvt::ingest::SensorSender::open(targets);
  REQUIRE(sender);
  usvt::ingest::ReplayOptions options;
  options.streams.camera = false;
  auto source = ReplaySource::open(seq.paths, options);
  REQUIRE(source);
  while (auto event = (*source)->next())
    REQUIRE(sender->send(*event).is_ok());
  CHECK(sender->counters().radar_datagrams == 3 * seq.radar.size());
  check_received(seq, r);
}

TEST_CASE("the usvt-sensor-send tool streams a sequence to the live sources", "[ingest][live]") {
  const std::string root = fixture::fresh_dir("sender_tool");
  const auto seq = fixture::write_sequence(root, {});
  Receivers r = open_receivers();
  const std::string command = std::string(USVT_SENSOR_SEND) + " --dataset " + root + " --seq seq01 --rate 0" +
                              " --radar-port " + std::to_string(r.radar->port()) + " --imu-port " +
                              std::to_string(r.imu->port()) + " --gps-port " + std::to_string(r.gps->port()) +
                              " --log-level warn > /dev/null";
  REQUIRE(std::system(command.c_str()) == 0);
  check_received(seq, r);
}

TEST_CASE("malformed datagrams are counted and the source keeps receiving", "[ingest][live]") {
  Receivers r = open_receivers();
  auto socket = usvt::ingest::UdpSocket::sender();
  REQUIRE(socket);
  const std::vector<std::uint8_t> garbage = {'n', 'o', 'p', 'e', 1, 2, 3, 4, 5, 6, 7, 8, 9};
  REQUIRE(socket->send_to("127.0.0.1", r.radar->port(), garbage.data(), garbage.size()).is_ok());
  auto imu_bytes = usvt::ingest::serialize_imu(usvt::ImuSample{}, 1);
  REQUIRE(socket->send_to("127.0.0.1", r.radar->port(), imu_bytes.data(), imu_bytes.size()).is_ok());
  auto truncated = imu_bytes;
  truncated.pop_back();
  REQUIRE(socket->send_to("127.0.0.1", r.imu->port(), truncated.data(), truncated.size()).is_ok());
  usvt::ImuSample good;
  good.stamp_ns = 123;
  auto good_bytes = usvt::ingest::serialize_imu(good, 5);  // counter jumps 1 -> 5: 3 datagrams lost
  REQUIRE(socket->send_to("127.0.0.1", r.imu->port(), imu_bytes.data(), imu_bytes.size()).is_ok());
  REQUIRE(socket->send_to("127.0.0.1", r.imu->port(), good_bytes.data(), good_bytes.size()).is_ok());
  const std::string nmea = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*00\r\n";
  REQUIRE(socket
              ->send_to("127.0.0.1", r.gps->port(), reinterpret_cast<const std::uint8_t*>(nmea.data()),
                        nmea.size())
              .is_ok());

  CHECK(drain<usvt::ingest::UdpRadarSource, usvt::RadarScan>(*r.radar).empty());
  const auto imu = drain<usvt::ingest::UdpImuSource, usvt::ImuSample>(*r.imu);
  CHECK(drain<usvt::ingest::NmeaGpsSource, usvt::GpsFix>(*r.gps).empty());
  REQUIRE(imu.size() == 2);
  CHECK(imu[1].stamp_ns == 123);
  const auto radar_health = r.radar->health();
  const auto imu_health = r.imu->health();
  CHECK(radar_health.errors == 2);  // garbage + an IMU datagram on the radar port
  CHECK(imu_health.errors == 1);
  CHECK(std::find(imu_health.counters.begin(), imu_health.counters.end(),
                  std::make_pair(std::string("datagram_gaps"), std::uint64_t{3})) !=
        imu_health.counters.end());
  CHECK(r.gps->nmea_counters().bad_checksum == 1);
}

TEST_CASE("samples without a sensor time are stamped with receive time minus latency", "[ingest][live]") {
  usvt::ingest::SensorClockConfig config;
  config.latency_ns = 5'000'000;
  usvt::ingest::SensorStamper stamper(config);
  CHECK(stamper.stamp(std::nullopt, 1'000'000'000) == 995'000'000);
  CHECK_FALSE(stamper.offset_estimate_ns());
  CHECK(stamper.stamp(900'000'000, 1'000'000'000) == 900'000'000);
  CHECK(stamper.stamp(1'000'000'000, 1'110'000'000) == 1'000'000'000);
  CHECK(stamper.stamp(1'100'000'000, 1'200'000'000) == 1'100'000'000);
  CHECK(*stamper.offset_estimate_ns() == 100'000'000);  // median of 100, 110, 100 ms

  SECTION("the sensor's time can be ignored by configuration") {
    config.use_sensor_time = false;
    usvt::ingest::SensorStamper receive_only(config);
    CHECK(receive_only.stamp(900'000'000, 1'000'000'000) == 995'000'000);
    CHECK(*receive_only.offset_estimate_ns() == 100'000'000);
  }
}

TEST_CASE("NMEA from a serial device is read, and a device that goes away is reopened", "[ingest][live]") {
  int master = -1;
  int slave = -1;
  char name[128] = {};
  REQUIRE(openpty(&master, &slave, name, nullptr, nullptr) == 0);
  usvt::ingest::NmeaGpsConfig config;
  config.transport = usvt::ingest::GpsTransport::kSerial;
  config.device = name;
  config.baud = 115200;
  config.reopen_initial_s = 0.001;
  config.reopen_max_s = 0.002;
  auto gps = usvt::ingest::NmeaGpsSource::open(config);
  REQUIRE(gps);
  const std::string text =
      "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n"
      "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n"
      "$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\r\n";
  REQUIRE(write(master, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  std::optional<usvt::GpsFix> fix;
  for (int i = 0; i < 20 && !fix; ++i) {
    auto got = (*gps)->next(kDrainTimeoutMs);
    REQUIRE(got);
    fix = *got;
  }
  REQUIRE(fix);
  CHECK(fix->stamp_ns == 764426119LL * 1'000'000'000);
  CHECK(fix->latitude_deg == Approx(48.1173));
  // The device goes away (the other end closes): the read fails, is counted, and the source keeps trying.
  close(slave);
  close(master);
  for (int i = 0; i < 5; ++i)
    REQUIRE((*gps)->next(10));
  const auto health = (*gps)->health();
  const auto disconnects = std::find_if(health.counters.begin(), health.counters.end(),
                                        [](const auto& c) { return c.first == "gps_disconnects"; });
  REQUIRE(disconnects != health.counters.end());
  CHECK(disconnects->second == 1);
}

TEST_CASE("a live camera reads a video file through VideoCapture and encodes JPEG",
          "[ingest][live][camera]") {
  const std::string dir = fixture::fresh_dir("camera");
  const std::string path = dir + "/clip.avi";
  {
    cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    REQUIRE(writer.isOpened());
    for (std::uint32_t f = 1; f <= 5; ++f)
      writer.write(fixture::test_image(64, 48, f));
  }
  usvt::ingest::LiveCameraConfig config;
  config.source = path;
  config.jpeg_quality = 95;
  config.reopen_initial_s = 0.001;
  config.reopen_max_s = 0.001;
  config.latency_ns = 1'000'000;
  usvt::ingest::LiveCamera camera(config);
  std::vector<usvt::CameraFrame> frames;
  for (int i = 0; i < 5; ++i) {
    auto got = camera.next(100);
    REQUIRE(got);
    REQUIRE(*got);
    frames.push_back(std::move(**got));
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& frame = frames[i];
    CHECK(frame.width_px == 64);
    CHECK(frame.height_px == 48);
    CHECK(frame.encoding == usvt::ImageEncoding::kJpeg);
    const cv::Mat decoded = cv::imdecode(frame.data, cv::IMREAD_COLOR);
    REQUIRE(!decoded.empty());
    const cv::Mat expected = fixture::test_image(64, 48, static_cast<std::uint32_t>(i + 1));
    CHECK(cv::norm(decoded, expected, cv::NORM_L1) / static_cast<double>(expected.total() * 3) < 8.0);
  }
  // End of file: the capture is lost, counted, and reopened (the file plays again from frame 1).
  auto end = camera.next(100);
  REQUIRE(end);
  CHECK_FALSE(*end);
  CHECK(camera.counters().lost == 1);
  std::optional<usvt::CameraFrame> again;
  for (int i = 0; i < 10 && !again; ++i) {
    auto got = camera.next(100);
    REQUIRE(got);
    again = std::move(*got);
  }
  REQUIRE(again);
  CHECK(camera.counters().reopens == 1);
  CHECK(again->frame == 6);  // live frame numbering keeps counting

  SECTION("raw BGR8 frames carry width * height * 3 bytes") {
    config.encoding = usvt::ImageEncoding::kBgr8;
    usvt::ingest::LiveCamera raw(config);
    auto got = raw.next(100);
    REQUIRE(got);
    REQUIRE(*got);
    CHECK((*got)->encoding == usvt::ImageEncoding::kBgr8);
    CHECK((*got)->data.size() == 64u * 48u * 3u);
  }
  SECTION("a source that cannot be opened is counted, not fatal") {
    config.source = dir + "/missing.avi";
    usvt::ingest::LiveCamera missing(config);
    for (int i = 0; i < 3; ++i) {
      auto got = missing.next(10);
      REQUIRE(got);
      CHECK_FALSE(*got);
    }
    CHECK(missing.counters().open_failures >= 2);
  }
}

TEST_CASE("camera source strings are told apart", "[ingest][live][camera]") {
  using usvt::ingest::CameraSourceKind;
  using usvt::ingest::classify_camera_source;
  CHECK(classify_camera_source("0") == CameraSourceKind::kIndex);
  CHECK(classify_camera_source("/dev/video2") == CameraSourceKind::kDevice);
  CHECK(classify_camera_source("nvarguscamerasrc ! video/x-raw(memory:NVMM) ! nvvidconv ! appsink") ==
        CameraSourceKind::kGstreamer);
  CHECK(classify_camera_source("rtsp://192.168.1.20:554/stream1") == CameraSourceKind::kNetwork);
  CHECK(classify_camera_source("clip.mp4") == CameraSourceKind::kFile);
}
