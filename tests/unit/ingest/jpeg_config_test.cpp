#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include "sequence_fixture.hpp"
#include "usvt/common/jpeg_header.hpp"
#include "usvt/ingest/config.hpp"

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

TEST_CASE("the JPEG check names the segment and the byte where it fails", "[ingest][jpeg]") {
  // SOI, then a DQT segment (FF DB) at byte 2 whose length runs past the EOI at byte 10.
  const std::vector<std::uint8_t> bytes = {0xFF, 0xD8, 0xFF, 0xDB, 0x01, 0x00,
                                           0x00, 0x00, 0x00, 0x00, 0xFF, 0xD9};
  auto info = usvt::check_jpeg(bytes.data(), bytes.size());
  REQUIRE_FALSE(info);
  CHECK(info.status().message() == "segment FFDB at byte 2 (length 256) runs past the end at 12");
  const std::vector<std::uint8_t> stray = {0xFF, 0xD8, 0x12, 0x34, 0xFF, 0xD9};
  auto stray_info = usvt::check_jpeg(stray.data(), stray.size());
  REQUIRE_FALSE(stray_info);
  CHECK(stray_info.status().message() == "expected a marker at byte 2 of 6, found 0x12");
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
