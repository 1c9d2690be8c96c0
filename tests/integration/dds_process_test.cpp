#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

#include "test_support.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/user_data.hpp"

using namespace usvt::dds;  // NOLINT(google-build-using-namespace): test file

TEST_CASE("a 5000-point radar scan crosses a process boundary unchanged", "[integration][dds]") {
  constexpr dds_domainid_t kDomain = 11;
  auto participant = Participant::create({kDomain, usvt::test::loopback_config()});
  REQUIRE(participant);
  auto topic = Topic<usvt_msg_RadarScan>::create(*participant, topics::kRadarScan);
  REQUIRE(topic);
  auto reader = Reader<usvt_msg_RadarScan>::create(*participant, *topic, QosProfile::kLockstep);
  REQUIRE(reader);
  auto ws = WaitSet::create(*participant);
  REQUIRE(ws);
  REQUIRE(ws->attach_reader(reader->handle(), 1).is_ok());

  usvt::test::ChildProcess child(usvt::test::binary_path("tests/integration/usvt_test_radar_publisher"),
                                 {std::to_string(kDomain), usvt::test::loopback_config(), "77", "5000"});
  std::vector<Owned<usvt_msg_RadarScan>> samples;
  while (samples.empty()) {
    auto woke = ws->wait(std::chrono::seconds(20));
    REQUIRE(woke);
    REQUIRE_FALSE(woke->empty());
    REQUIRE(reader->take(samples));
  }
  CHECK(child.wait(20000) == 0);
  REQUIRE(samples.size() == 1);
  const usvt::RadarScan expected = usvt::test::make_radar_scan(77, 5000);
  const usvt::RadarScan got = from_message(samples[0].get());
  CHECK(samples[0]->header.seq == 1);
  CHECK(samples[0]->header.source_stamp_ns == 42);
  CHECK(got.sequence == expected.sequence);
  CHECK(got.frame == expected.frame);
  CHECK(got.stamp_ns == expected.stamp_ns);
  REQUIRE(got.points.size() == 5000);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < got.points.size(); ++i) {
    const auto& a = got.points[i];
    const auto& b = expected.points[i];
    const bool same = a.range_m == b.range_m && a.doppler_mps == b.doppler_mps &&
                      a.azimuth_deg == b.azimuth_deg && a.elevation_deg == b.elevation_deg &&
                      a.power_db == b.power_db && a.x_m == b.x_m && a.y_m == b.y_m && a.z_m == b.z_m &&
                      a.comp_height_m == b.comp_height_m && a.comp_velocity_mps == b.comp_velocity_mps &&
                      a.u_px == b.u_px && a.v_px == b.v_px && a.label == b.label &&
                      a.instance == b.instance && a.flags == b.flags;
    if (!same) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("a writer waiting for its readers does not count observers (usvt-spy, viewers)",
          "[integration][dds]") {
  constexpr dds_domainid_t kDomain = 19;
  auto participant = Participant::create({kDomain, usvt::test::loopback_config()});
  REQUIRE(participant);
  auto topic = Topic<usvt_msg_RadarScan>::create(*participant, topics::kRadarScan);
  REQUIRE(topic);
  auto writer = Writer<usvt_msg_RadarScan>::create(*participant, *topic, QosProfile::kLockstep);
  REQUIRE(writer);
  // An observer joins first, as a spy started before the pipeline does.
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_userdata(qos, usvt::dds::kObserverUserData, std::strlen(usvt::dds::kObserverUserData));
  const usvt::dds::Entity observer(dds_create_reader(participant->handle(), topic->handle(), qos, nullptr));
  dds_delete_qos(qos);
  REQUIRE(observer.valid());
  dds_publication_matched_status_t st;
  REQUIRE(dds_get_publication_matched_status(writer->handle(), &st) == DDS_RETCODE_OK);
  CHECK(st.current_count == 1);  // matched, but no stage
  const auto none = writer->wait_for_readers(1, std::chrono::milliseconds(300));
  CHECK(none.code() == usvt::StatusCode::kTimeout);
  auto stage = Reader<usvt_msg_RadarScan>::create(*participant, *topic, QosProfile::kLockstep);
  REQUIRE(stage);
  CHECK(writer->wait_for_readers(1, std::chrono::seconds(10)).is_ok());
  const auto counted = writer->matched_readers();
  REQUIRE(counted);
  CHECK(*counted == 1);
}

TEST_CASE("a service reports READY=1, then STOPPING=1 on SIGTERM", "[integration][notify]") {
  const std::string path = "/tmp/usvt-notify-it-" + std::to_string(::getpid());
  ::unlink(path.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path.c_str());
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  timeval timeout{20, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  usvt::test::ChildProcess child(usvt::test::binary_path("tests/integration/usvt_test_service_peer"), {});
  ::unsetenv("NOTIFY_SOCKET");

  const auto receive = [fd] {
    char buffer[256] = {};
    const ssize_t n = ::recv(fd, buffer, sizeof(buffer) - 1, 0);
    return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
  };
  const std::string ready = receive();
  CHECK(ready.rfind("READY=1", 0) == 0);
  child.signal(SIGTERM);
  CHECK(receive() == "STOPPING=1");
  CHECK(child.wait(20000) == 0);
  ::close(fd);
  ::unlink(path.c_str());
}
