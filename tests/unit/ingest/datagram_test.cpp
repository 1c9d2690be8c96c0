#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "usvt/ingest/datagram.hpp"

using usvt::ingest::DatagramError;
using usvt::ingest::parse_datagram;

namespace {

usvt::RadarScan make_scan(std::size_t points) {
  usvt::RadarScan scan;
  scan.frame = 42;
  scan.stamp_ns = 1'700'000'000'123'456'789;
  for (std::size_t i = 0; i < points; ++i) {
    usvt::RadarPoint p;
    p.range_m = 1.5F * static_cast<float>(i);
    p.doppler_mps = -0.25F;
    p.azimuth_deg = 3.0F;
    p.elevation_deg = -1.0F;
    p.power_db = 14.5F;
    p.x_m = 1.0F;
    p.y_m = -2.0F;
    p.z_m = 0.5F;
    p.comp_height_m = 0.75F;
    p.comp_velocity_mps = 0.125F;
    p.u_px = 960.5F;
    p.v_px = 540.25F;
    p.label = static_cast<std::int16_t>(i % 3);
    p.instance = static_cast<std::int32_t>(i);
    p.flags = usvt::kPointHasUv | usvt::kPointHasLabel;
    scan.points.push_back(p);
  }
  return scan;
}

bool same_point(const usvt::RadarPoint& a, const usvt::RadarPoint& b) {
  return a.range_m == b.range_m && a.doppler_mps == b.doppler_mps && a.azimuth_deg == b.azimuth_deg &&
         a.elevation_deg == b.elevation_deg && a.power_db == b.power_db && a.x_m == b.x_m && a.y_m == b.y_m &&
         a.z_m == b.z_m && a.comp_height_m == b.comp_height_m && a.comp_velocity_mps == b.comp_velocity_mps &&
         a.u_px == b.u_px && a.v_px == b.v_px && a.label == b.label && a.instance == b.instance &&
         a.flags == b.flags;
}

usvt::ingest::RadarPart part_of(const std::vector<std::uint8_t>& bytes) {
  auto parsed = parse_datagram(bytes.data(), bytes.size());
  REQUIRE(parsed.datagram);
  return std::get<usvt::ingest::RadarPart>(parsed.datagram->body);
}

}  // namespace

TEST_CASE("an IMU sample round-trips through its datagram", "[ingest][datagram]") {
  usvt::ImuSample s;
  s.stamp_ns = -5;
  s.pitch_deg = 1.25;
  s.roll_deg = -0.5;
  s.yaw_deg = 359.875;
  s.angular_velocity_radps[0] = 0.1;
  s.linear_velocity_mps[2] = -3.0;
  s.magnetic_field_ut[1] = 48.0;
  const auto bytes = usvt::ingest::serialize_imu(s, 77);
  REQUIRE(bytes.size() == usvt::ingest::kDatagramHeaderBytes + usvt::ingest::kImuPayloadBytes);
  CHECK(std::equal(bytes.begin(), bytes.begin() + 4, "USVD"));
  const auto parsed = parse_datagram(bytes.data(), bytes.size());
  REQUIRE(parsed.datagram);
  CHECK(parsed.datagram->counter == 77);
  const auto& got = std::get<usvt::ingest::ImuDatagram>(parsed.datagram->body).sample;
  CHECK(got.stamp_ns == -5);
  CHECK(got.yaw_deg == 359.875);
  CHECK(got.angular_velocity_radps[0] == 0.1);
  CHECK(got.linear_velocity_mps[2] == -3.0);
  CHECK(got.magnetic_field_ut[1] == 48.0);
}

TEST_CASE("a large radar scan is split into MTU-sized parts and reassembled in any order",
          "[ingest][datagram]") {
  const usvt::RadarScan scan = make_scan(500);
  std::uint32_t counter = 10;
  auto datagrams = usvt::ingest::serialize_radar(scan, 3, counter);
  REQUIRE(datagrams.size() > 1);
  CHECK(counter == 10 + datagrams.size());
  for (const auto& d : datagrams)
    CHECK(d.size() <= usvt::ingest::kDefaultMaxDatagramBytes);
  std::mt19937 rng(7);
  std::shuffle(datagrams.begin(), datagrams.end(), rng);
  usvt::ingest::RadarReassembler reassembler;
  std::optional<usvt::RadarScan> done;
  for (std::size_t i = 0; i < datagrams.size(); ++i) {
    auto result = reassembler.add(part_of(datagrams[i]));
    if (i + 1 < datagrams.size()) {
      CHECK_FALSE(result);
    } else {
      done = std::move(result);
    }
  }
  REQUIRE(done);
  CHECK(done->stamp_ns == scan.stamp_ns);
  CHECK(done->frame == 42);
  REQUIRE(done->points.size() == 500);
  for (std::size_t i = 0; i < 500; ++i)
    CHECK(same_point(done->points[i], scan.points[i]));
  CHECK(reassembler.counters().scans == 1);
}

TEST_CASE("an empty radar scan travels as one part", "[ingest][datagram]") {
  std::uint32_t counter = 0;
  const auto datagrams = usvt::ingest::serialize_radar(make_scan(0), 1, counter);
  REQUIRE(datagrams.size() == 1);
  usvt::ingest::RadarReassembler reassembler;
  const auto scan = reassembler.add(part_of(datagrams[0]));
  REQUIRE(scan);
  CHECK(scan->points.empty());
}

TEST_CASE("duplicate parts and scans left incomplete are counted", "[ingest][datagram]") {
  std::uint32_t counter = 0;
  const auto first = usvt::ingest::serialize_radar(make_scan(100), 1, counter);
  REQUIRE(first.size() >= 3);
  usvt::ingest::RadarReassembler reassembler(2);
  CHECK_FALSE(reassembler.add(part_of(first[0])));
  CHECK_FALSE(reassembler.add(part_of(first[0])));
  CHECK(reassembler.counters().duplicate_parts == 1);
  // Two newer scans open while scan 1 still misses parts: scan 1 is evicted.
  const auto second = usvt::ingest::serialize_radar(make_scan(100), 2, counter);
  const auto third = usvt::ingest::serialize_radar(make_scan(100), 3, counter);
  CHECK_FALSE(reassembler.add(part_of(second[0])));
  CHECK_FALSE(reassembler.add(part_of(third[0])));
  CHECK(reassembler.counters().incomplete_scans == 1);
  std::optional<usvt::RadarScan> done;
  for (std::size_t i = 1; i < third.size(); ++i)
    done = reassembler.add(part_of(third[i]));
  REQUIRE(done);
  CHECK(done->points.size() == 100);
}

TEST_CASE("a scan whose parts carry fewer points than its claimed total is dropped without allocating it",
          "[ingest][datagram]") {
  // One part of 3 points claiming 4,294,967,295 in the scan (found by the datagram fuzzer: the reassembler
  // used to reserve the claimed total, 240 GB).
  std::uint32_t counter = 0;
  const auto bytes = usvt::ingest::serialize_radar(make_scan(3), 7, counter);
  REQUIRE(bytes.size() == 1);
  auto lying = bytes[0];
  const std::size_t total_at = usvt::ingest::kDatagramHeaderBytes + 24;
  for (std::size_t i = 0; i < 4; ++i)
    lying[total_at + i] = 0xFF;
  usvt::ingest::RadarReassembler reassembler;
  CHECK_FALSE(reassembler.add(part_of(lying)));
  CHECK(reassembler.counters().inconsistent_parts == 1);
  CHECK(reassembler.counters().scans == 0);
  // The honest datagram of the same scan still gets through.
  const auto scan = reassembler.add(part_of(bytes[0]));
  REQUIRE(scan);
  CHECK(scan->points.size() == 3);
}

TEST_CASE("malformed datagrams are rejected with the reason", "[ingest][datagram]") {
  usvt::ImuSample s;
  auto good = usvt::ingest::serialize_imu(s, 1);
  SECTION("too short") {
    CHECK(*parse_datagram(good.data(), 8).error == DatagramError::kTooShort);
  }
  SECTION("bad magic") {
    good[0] = 'X';
    CHECK(*parse_datagram(good.data(), good.size()).error == DatagramError::kBadMagic);
  }
  SECTION("unknown version") {
    good[4] = 9;
    CHECK(*parse_datagram(good.data(), good.size()).error == DatagramError::kBadVersion);
  }
  SECTION("unknown type") {
    good[5] = 7;
    CHECK(*parse_datagram(good.data(), good.size()).error == DatagramError::kUnknownType);
  }
  SECTION("truncated payload") {
    CHECK(*parse_datagram(good.data(), good.size() - 1).error == DatagramError::kBadLength);
  }
  SECTION("radar point count disagreeing with the length") {
    std::uint32_t counter = 0;
    auto radar = usvt::ingest::serialize_radar(make_scan(3), 1, counter)[0];
    radar[12 + 20] = 4;  // point_count
    CHECK(*parse_datagram(radar.data(), radar.size()).error == DatagramError::kBadLength);
  }
  SECTION("radar part index beyond the part count") {
    std::uint32_t counter = 0;
    auto radar = usvt::ingest::serialize_radar(make_scan(3), 1, counter)[0];
    radar[12 + 16] = 5;  // part_index
    CHECK(*parse_datagram(radar.data(), radar.size()).error == DatagramError::kBadPart);
  }
}
