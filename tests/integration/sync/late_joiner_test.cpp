// usvt-sync publishes its calibration once, on a latched (transient-local) topic; a stage that starts after
// that gets it at once from the writer's history, without usvt-sync publishing again. Domain 41.

#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "usvt/dataset/calibration_io.hpp"

namespace {

constexpr int kDomain = 41;

usvt::Calibration distinctive_calibration(const std::string& source) {
  usvt::Calibration c;
  c.source = source;
  c.image_width_px = 1280;
  c.image_height_px = 720;
  c.camera_matrix = {901.25, 0.0, 641.5, 0.0, 899.75, 361.25, 0.0, 0.0, 1.0};
  c.distortion = {-0.031, 0.0042, 0.0001, -0.0002, 0.0};
  c.radar_to_camera = {0.0, -1.0, 0.0, 0.12, 0.0, 0.0, -1.0, 0.34, 1.0, 0.0, 0.0, -0.56, 0.0, 0.0, 0.0, 1.0};
  c.radar_time_offset_ns = 23'000'000;
  return c;
}

std::map<std::string, double> read_key_values(const std::string& path) {
  std::map<std::string, double> out;
  std::ifstream in(path);
  std::string key;
  double value = 0.0;
  while (in >> key >> value)
    out[key] = value;
  return out;
}

// A unix datagram socket standing in for systemd's notify socket.
class NotifySocket {
 public:
  explicit NotifySocket(std::string path) : path_(std::move(path)) {
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path_.c_str());
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    timeval timeout{20, 0};
    if (bound_) ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  }
  ~NotifySocket() {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] bool bound() const { return bound_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  // The next message (up to 20 s), empty on a timeout.
  std::string receive() const {
    char buffer[512] = {};
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer) - 1, 0);
    return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

}  // namespace

TEST_CASE("a stage started after usvt-sync receives the latched calibration at once",
          "[integration][sync][dds]") {
  const std::string work = "/tmp/usvt-sync-late-joiner-" + std::to_string(::getpid());
  REQUIRE(std::system(("mkdir -p " + work).c_str()) == 0);
  const std::string calib_path = work + "/calibration.yaml";
  const usvt::Calibration sent = distinctive_calibration(calib_path);
  REQUIRE(usvt::dataset::write_calibration_yaml(calib_path, sent).is_ok());
  const std::string config_path = work + "/sync.yaml";
  {
    std::ofstream config(config_path);
    config << "sync:\n  calibration:\n    file: " << calib_path
           << "\n    image_width: 1280\n    image_height: 720\n";
  }

  // usvt-sync says READY=1 only after it has written the calibration.
  NotifySocket notify(work + "/notify.sock");
  REQUIRE(notify.bound());
  ::setenv("NOTIFY_SOCKET", notify.path().c_str(), 1);
  usvt::test::ChildProcess sync(usvt::test::binary_path("services/sync/usvt-sync"),
                                {"--config", config_path, "--dds-config", usvt::test::loopback_config(),
                                 "--domain", std::to_string(kDomain), "--log-level", "warn"});
  ::unsetenv("NOTIFY_SOCKET");
  std::string message = notify.receive();
  while (!message.empty() && message.rfind("READY=1", 0) != 0)
    message = notify.receive();  // STATUS= or WATCHDOG= lines before READY
  REQUIRE(message.rfind("READY=1", 0) == 0);

  // Only now does the late stage start.
  const std::string out_prefix = work + "/received";
  usvt::test::ChildProcess late(
      usvt::test::binary_path("tests/integration/sync/usvt_test_calibration_late_reader"),
      {std::to_string(kDomain), usvt::test::loopback_config(), out_prefix});
  REQUIRE(late.wait(30000) == 0);

  const auto facts = read_key_values(out_prefix + ".txt");
  REQUIRE(facts.count("revision") == 1);
  CHECK(facts.at("samples") == 1.0);
  CHECK(facts.at("revision") == 1.0);  // the one publication, made before the reader existed
  INFO("match to data: " << facts.at("match_to_data_ms") << " ms");
  CHECK(facts.at("match_to_data_ms") < 2000.0);  // from the history, not from a later re-publication

  auto got = usvt::dataset::read_calibration_yaml(out_prefix + ".yaml");
  REQUIRE(got);
  CHECK(got->image_width_px == sent.image_width_px);
  CHECK(got->image_height_px == sent.image_height_px);
  CHECK(got->camera_matrix == sent.camera_matrix);
  CHECK(got->distortion == sent.distortion);
  CHECK(got->radar_to_camera == sent.radar_to_camera);
  CHECK(got->radar_time_offset_ns == sent.radar_time_offset_ns);

  sync.signal(SIGTERM);
  CHECK(sync.wait(20000) == 0);
  REQUIRE(std::system(("rm -rf " + work).c_str()) == 0);
}
