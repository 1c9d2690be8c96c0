// usvt-ingest in live mode as a real process (domain 45): usvt-sensor-send streams a small simulated
// sequence's radar scans and IMU samples as usvt datagrams and its GPS fixes as NMEA over UDP, the camera
// reads a video file written here, and a subscriber process receives every sample over DDS. One malformed
// datagram and one NMEA sentence with a wrong checksum are sent as well: both are skipped, logged and counted
// in the stage health, and the process keeps running until SIGTERM stops it cleanly.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <opencv2/videoio.hpp>

#include "../../unit/ingest/sequence_fixture.hpp"
#include "test_support.hpp"
#include "usvt/ingest/io.hpp"

namespace {

constexpr int kDomain = 45;
constexpr int kVideoFrames = 15;

std::uint16_t free_udp_port() {
  auto socket = usvt::ingest::UdpSocket::bind("127.0.0.1", 0, 0);
  REQUIRE(socket);
  return socket->local_port();
}

void send_udp(std::uint16_t port, const std::string& bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port);
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const auto sent =
      ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  ::close(fd);
  REQUIRE(sent == static_cast<ssize_t>(bytes.size()));
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("live ingest publishes UDP radar/IMU, NMEA GPS and a video camera, and counts bad input") {
  namespace fixture = usvt::ingest::testing;
  const std::string dir = fixture::fresh_dir("live_process");
  fixture::SequenceSpec spec;
  spec.frames = 20;
  spec.radar_points = 60;  // three datagram parts per scan
  const fixture::WrittenSequence seq = fixture::write_sequence(dir + "/data", spec);
  REQUIRE(seq.radar.size() == 19);
  REQUIRE(seq.gps.size() == 20);
  REQUIRE(seq.imu.size() == 100);

  const std::string video = dir + "/camera.avi";
  {
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, cv::Size(160, 120));
    REQUIRE(writer.isOpened());
    for (int f = 1; f <= kVideoFrames; ++f)
      writer.write(fixture::test_image(160, 120, static_cast<std::uint32_t>(f)));
  }

  const std::uint16_t radar_port = free_udp_port();
  const std::uint16_t imu_port = free_udp_port();
  const std::uint16_t gps_port = free_udp_port();
  const std::string config = dir + "/ingest-live.yaml";
  {
    std::ofstream out(config);
    out << "ingest:\n  mode: live\n  live:\n"
        << "    camera: {enabled: true, source: \"" << video
        << "\", fps: 30, encoding: jpeg, jpeg_quality: 80, latency_ms: 20, reopen_initial_s: 0.05, "
           "reopen_max_s: 0.2}\n"
        << "    radar: {enabled: true, bind_address: 127.0.0.1, port: " << radar_port << "}\n"
        << "    imu: {enabled: true, bind_address: 127.0.0.1, port: " << imu_port << "}\n"
        << "    gps: {enabled: true, transport: udp, bind_address: 127.0.0.1, port: " << gps_port << "}\n";
  }

  const std::string dds_config = usvt::test::loopback_config();
  const std::string ingest_log = dir + "/ingest.log";
  // Through a shell only to send its log to a file; exec keeps the pid, so signals reach usvt-ingest itself.
  usvt::test::ChildProcess ingest(
      "/bin/sh", {"-c", "exec " + usvt::test::binary_path("services/ingest/usvt-ingest") + " --config " +
                            config + " --dds-config " + dds_config + " --domain " + std::to_string(kDomain) +
                            " --lockstep --health-period-ms 100 --quiet --camera-readers 1 --radar-readers 1"
                            " --nav-readers 1 2> " +
                            ingest_log});

  // Wants every sensor sample, and health counters that show the two bad inputs.
  const std::string subscriber_command =
      "timeout 90 " + usvt::test::binary_path("tests/integration/usvt_test_ingest_live_subscriber") + " " +
      std::to_string(kDomain) + " " + dds_config + " " + std::to_string(kVideoFrames) + " " +
      std::to_string(seq.radar.size()) + " " + std::to_string(seq.imu.size()) + " " +
      std::to_string(seq.gps.size()) + " 'radar_received>=19' 'imu_received>=100' 'gps_received>=20'" +
      " 'camera_received>=" + std::to_string(kVideoFrames) +
      "' 'radar_malformed_datagrams>=1' 'radar_bad>=1'" +
      " 'gps_nmea_bad_checksum>=1' 'gps_bad>=1' 'imu_bad>=0' 'camera_latency_us>=0' 'gps_clock_offset_us>=0'";
  FILE* subscriber = popen(subscriber_command.c_str(), "r");
  REQUIRE(subscriber != nullptr);
  std::map<std::string, std::string> got;
  char line[512];
  // "matched": the ingest's writers exist, so its UDP ports are bound (sources open before the participant).
  REQUIRE(std::fgets(line, sizeof(line), subscriber) != nullptr);
  REQUIRE(std::string(line) == "matched\n");

  usvt::test::ChildProcess sender(
      usvt::test::binary_path("services/ingest/usvt-sensor-send"),
      {"--dataset", dir + "/data", "--seq", spec.name, "--radar-port", std::to_string(radar_port),
       "--imu-port", std::to_string(imu_port), "--gps-port", std::to_string(gps_port), "--rate", "4",
       "--log-level", "warn"});
  REQUIRE(sender.wait(60000) == 0);
  send_udp(radar_port, std::string("USVD\x01\x01\x10\x00", 8));  // header cut short: malformed
  send_udp(gps_port, "$GPGGA,120000.000,3113.8240,N,12128.4220,E,1,11,0.9,4.5,M,0.0,M,,*00\r\n");

  while (std::fgets(line, sizeof(line), subscriber) != nullptr) {
    std::string text(line);
    if (!text.empty() && text.back() == '\n') text.pop_back();
    const auto space = text.find(' ');
    got[text.substr(0, space)] = space == std::string::npos ? "" : text.substr(space + 1);
  }
  const int subscriber_status = pclose(subscriber);
  INFO(read_file(ingest_log));
  REQUIRE(got.count("done") == 1);
  CHECK(subscriber_status == 0);

  // Every datagram-borne sample exactly once, with its sensor time and values.
  CHECK(got["radar_count"] == "19");
  CHECK(got["imu_count"] == "100");
  CHECK(got["gps_count"] == "20");
  CHECK(std::stoi(got["camera_count"]) >= kVideoFrames);
  CHECK(got["radar_stamp_ns"] == std::to_string(seq.radar[0].stamp_ns));
  CHECK(got["radar_frame"] == "1");
  CHECK(got["radar_points"] == "60");
  CHECK(std::stod(got["radar_point0_range_m"]) == Approx(seq.radar[0].points[0].range_m));
  CHECK(std::stod(got["radar_point0_x_m"]) == Approx(seq.radar[0].points[0].x_m));
  CHECK(got["imu_stamp_ns"] == std::to_string(seq.imu[0].stamp_ns));
  CHECK(std::stod(got["imu_pitch_deg"]) == Approx(0.5));
  CHECK(std::stod(got["imu_yaw_deg"]) == Approx(87.0));
  CHECK(got["gps_stamp_ns"] == std::to_string(seq.gps[0].stamp_ns));  // NMEA UTC, to the millisecond
  CHECK(std::stod(got["gps_latitude_deg"]) == Approx(seq.gps[0].latitude_deg).margin(1e-6));
  CHECK(std::stod(got["gps_longitude_deg"]) == Approx(seq.gps[0].longitude_deg).margin(1e-6));
  CHECK(got["camera_width"] == "160");
  CHECK(got["camera_height"] == "120");
  CHECK(got["camera_encoding"] == "0");  // ENCODING_JPEG
  CHECK(got["camera_jpeg_soi"] == "1");
  CHECK(got["camera_sequence"] == "live");

  // The bad input, counted once each; the receive-time latency and the GPS clock offset are reported.
  CHECK(got["radar_malformed_datagrams"] == "1");
  CHECK(got["radar_bad"] == "1");
  CHECK(got["gps_nmea_bad_checksum"] == "1");
  CHECK(got["gps_bad"] == "1");
  CHECK(got["imu_bad"] == "0");
  CHECK(got["camera_latency_us"] == "20000");
  CHECK(got["gps_clock_offset_us"] != "missing");

  ingest.signal(SIGTERM);
  CHECK(ingest.wait(20000) == 0);
  const std::string log = read_file(ingest_log);
  CHECK(log.find("radar udp:" + std::to_string(radar_port) + ": malformed datagram of 8 bytes") !=
        std::string::npos);
  CHECK(log.find("gps udp:" + std::to_string(gps_port) + ": line") != std::string::npos);
  CHECK(log.find("bad checksum") != std::string::npos);
}
