#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include "sequence_fixture.hpp"
#include "usvt/ingest/config.hpp"
#include "usvt/common/jpeg_header.hpp"

TEST_CASE("the JPEG check accepts encoder output and reads its size", "[ingest][jpeg]") {
  std::vector<std::uint8_t> jpeg;
  REQUIRE(cv::imencode(".jpg", usvt::ingest::testing::test_image(120, 34, 1), jpeg));
  auto info = usvt::check_jpeg(jpeg.data(), jpeg.size());
  REQUIRE(info);
  CHECK(info->width_px == 120);
  CHECK(info->height_px == 34);
  SECTION("zero padding after EOI is tolerated") {
    jpeg.resize(jpeg.size() + 16, 0);
    CHECK(usvt::check_jpeg(jpeg.data(), jpeg.size()));
  }
}

TEST_CASE("the JPEG check rejects truncated and foreign bytes", "[ingest][jpeg]") {
  std::vector<std::uint8_t> jpeg;
  REQUIRE(cv::imencode(".jpg", usvt::ingest::testing::test_image(32, 32, 2), jpeg));
  const std::vector<std::uint8_t> truncated(jpeg.begin(),
                                            jpeg.begin() + static_cast<std::ptrdiff_t>(jpeg.size() / 2));
  CHECK_FALSE(usvt::check_jpeg(truncated.data(), truncated.size()));
  std::vector<std::uint8_t> png;
  REQUIRE(cv::imencode(".png", usvt::ingest::testing::test_image(32, 32, 2), png));
  CHECK_FALSE(usvt::check_jpeg(png.data(), png.size()));
  CHECK_FALSE(usvt::check_jpeg(nullptr, 0));
  // SOI + EOI only: complete markers but no frame header.
  const std::vector<std::uint8_t> empty = {0xFF, 0xD8, 0xFF, 0xD9};
  CHECK_FALSE(usvt::check_jpeg(empty.data(), empty.size()));
}

TEST_CASE("the deployed ingest.yaml loads", "[ingest][config]") {
  auto config =
      usvt::ingest::load_ingest_config_file(std::string(USVT_SOURCE_DIR) + "/deploy/config/ingest.yaml");
  REQUIRE(config);
  CHECK(config->mode == usvt::ingest::IngestMode::kReplay);
  CHECK(config->replay.clock.rate == 1.0);
  CHECK(config->live.gps.assembler.expected_kinds ==
        (usvt::ingest::nmea::kGga | usvt::ingest::nmea::kRmc | usvt::ingest::nmea::kVtg));
}

TEST_CASE("bad ingest configuration names every bad key", "[ingest][config]") {
  auto reader = usvt::config::ConfigReader::from_string(
      "ingest:\n  mode: replay\n  replay:\n    rate: -2\n    pacing: fast\n  live:\n    radar:\n      "
      "enabled: true\n"
      "  typo_key: 1\n",
      "test.yaml");
  REQUIRE(reader);
  static_cast<void>(usvt::ingest::load_ingest_config(*reader));
  const usvt::Status status = reader->finish();
  REQUIRE_FALSE(status.is_ok());
  CHECK(status.message().find("ingest.replay.rate") != std::string::npos);
  CHECK(status.message().find("ingest.replay.pacing") != std::string::npos);
  CHECK(status.message().find("ingest.live.radar.port") != std::string::npos);
  CHECK(status.message().find("typo_key") != std::string::npos);
}

TEST_CASE("live sources open as the configuration enables them", "[ingest][config]") {
  usvt::ingest::LiveConfig live;
  live.radar_enabled = true;
  live.radar.listen.bind_address = "127.0.0.1";
  live.gps_enabled = true;
  live.gps.transport = usvt::ingest::GpsTransport::kUdp;
  live.gps.listen.bind_address = "127.0.0.1";
  auto sources = usvt::ingest::open_live_sources(live);
  REQUIRE(sources);
  CHECK(sources->radar);
  CHECK(sources->gps);
  CHECK_FALSE(sources->imu);
  CHECK_FALSE(sources->camera);
  SECTION("an address that cannot be bound is an error naming it") {
    live.radar.listen.bind_address = "256.1.1.1";
    auto bad = usvt::ingest::open_live_sources(live);
    REQUIRE_FALSE(bad);
    CHECK(bad.status().message().find("256.1.1.1") != std::string::npos);
  }
}
