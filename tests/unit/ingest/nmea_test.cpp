#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "usvt/ingest/nmea.hpp"

namespace nmea = usvt::ingest::nmea;

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

std::vector<nmea::Sentence> feed_all(nmea::NmeaStream& stream, const std::string& text) {
  std::vector<nmea::Sentence> out;
  stream.feed(text, [&](const nmea::Sentence& s) { out.push_back(s); });
  return out;
}

}  // namespace

TEST_CASE("valid GGA, RMC and VTG sentences parse to their fields", "[ingest][nmea]") {
  SECTION("GGA") {
    const auto r = nmea::parse_sentence("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47");
    REQUIRE(r.sentence);
    const auto& gga = std::get<nmea::Gga>(*r.sentence);
    CHECK(*gga.time_of_day_ns == (12 * 3600 + 35 * 60 + 19) * kNsPerS);
    CHECK(*gga.latitude_deg == Approx(48.0 + 7.038 / 60.0).epsilon(1e-12));
    CHECK(*gga.longitude_deg == Approx(11.0 + 31.0 / 60.0).epsilon(1e-12));
    CHECK(gga.fix_quality == 1);
    CHECK(*gga.satellites == 8);
    CHECK(*gga.altitude_m == Approx(545.4));
  }
  SECTION("RMC with date") {
    const auto r =
        nmea::parse_sentence("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n");
    REQUIRE(r.sentence);
    const auto& rmc = std::get<nmea::Rmc>(*r.sentence);
    CHECK(rmc.active);
    CHECK(*rmc.speed_kn == Approx(22.4));
    CHECK(*rmc.course_true_deg == Approx(84.4));
    // 1994-03-23 12:35:19 UTC = 764426119 s since the epoch.
    CHECK(*rmc.date_days * 86400 + 12 * 3600 + 35 * 60 + 19 == 764426119);
  }
  SECTION("VTG") {
    const auto r = nmea::parse_sentence("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48");
    REQUIRE(r.sentence);
    const auto& vtg = std::get<nmea::Vtg>(*r.sentence);
    CHECK(*vtg.course_true_deg == Approx(54.7));
    CHECK(*vtg.course_magnetic_deg == Approx(34.4));
    CHECK(*vtg.speed_kph == Approx(10.2));
  }
  SECTION("other talkers, south and west hemispheres, fractional seconds") {
    const auto r =
        nmea::parse_sentence("$GNGGA,235959.50,5230.1234567,N,01322.7654321,W,2,12,0.8,35.2,M,41.0,M,,*5B");
    REQUIRE(r.sentence);
    const auto& gga = std::get<nmea::Gga>(*r.sentence);
    CHECK(*gga.time_of_day_ns == (23 * 3600 + 59 * 60 + 59) * kNsPerS + 500'000'000);
    CHECK(*gga.longitude_deg == Approx(-(13.0 + 22.7654321 / 60.0)).epsilon(1e-12));
    CHECK(gga.fix_quality == 2);
  }
}

TEST_CASE("sentences with empty fields parse with the values absent", "[ingest][nmea]") {
  const auto gga = nmea::parse_sentence("$GPGGA,,,,,,0,00,99.99,,,,,,*48");
  REQUIRE(gga.sentence);
  const auto& g = std::get<nmea::Gga>(*gga.sentence);
  CHECK_FALSE(g.time_of_day_ns);
  CHECK_FALSE(g.latitude_deg);
  CHECK_FALSE(g.altitude_m);
  CHECK(g.fix_quality == 0);
  const auto rmc = nmea::parse_sentence("$GNRMC,,V,,,,,,,,,,N*4D");
  REQUIRE(rmc.sentence);
  CHECK_FALSE(std::get<nmea::Rmc>(*rmc.sentence).active);
  CHECK_FALSE(std::get<nmea::Rmc>(*rmc.sentence).date_days);
  const auto vtg = nmea::parse_sentence("$GNVTG,,,,,,,,,N*2E");
  REQUIRE(vtg.sentence);
  CHECK_FALSE(std::get<nmea::Vtg>(*vtg.sentence).speed_kph);

  SECTION("an epoch without a position yields no fix and is counted") {
    nmea::NmeaCounters counters;
    nmea::FixAssembler assembler;
    CHECK(assembler.add(*gga.sentence, 0, counters).empty());
    CHECK(assembler.add(*rmc.sentence, 0, counters).empty());
    CHECK(assembler.add(*vtg.sentence, 0, counters).empty());
    CHECK(counters.incomplete_epochs == 1);
    CHECK(counters.fixes == 0);
  }
}

TEST_CASE("bad checksums, malformed and unsupported sentences are rejected and counted", "[ingest][nmea]") {
  CHECK(*nmea::parse_sentence("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*48").error ==
        nmea::SentenceError::kBadChecksum);
  CHECK(*nmea::parse_sentence("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,").error ==
        nmea::SentenceError::kBadChecksum);
  CHECK(*nmea::parse_sentence("GPGGA,123519*00").error == nmea::SentenceError::kNoDollar);
  CHECK(*nmea::parse_sentence("$GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00*74").error ==
        nmea::SentenceError::kUnsupported);
  // Correct checksum, but a latitude that is not a number.
  const std::string body = "GPGGA,123519,48x7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
  char tail[8];
  std::snprintf(tail, sizeof(tail), "*%02X", nmea::checksum(body));
  CHECK(*nmea::parse_sentence("$" + body + tail).error == nmea::SentenceError::kMalformed);

  nmea::NmeaStream stream;
  const auto sentences = feed_all(stream,
                                  "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n"
                                  "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*00\r\n"
                                  "garbage\r\n"
                                  "$GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00*74\r\n"
                                  "$" +
                                      body + tail + "\r\n" + std::string(300, 'x') + "\r\n");
  CHECK(sentences.size() == 1);
  CHECK(stream.counters().sentences == 1);
  CHECK(stream.counters().bad_checksum == 1);
  CHECK(stream.counters().malformed == 2);
  CHECK(stream.counters().unsupported == 1);
  CHECK(stream.counters().overlong == 1);
}

TEST_CASE("GGA counts that are no whole numbers in range are malformed, not cast", "[ingest][nmea]") {
  // A fuzzer found a satellite count of 4.4e41, whose conversion to int was undefined behaviour.
  const auto with_counts = [](const std::string& quality, const std::string& satellites) {
    const std::string body =
        "GPGGA,123519,4807.038,N,01131.000,E," + quality + "," + satellites + ",0.9,545.4,M,46.9,M,,";
    char tail[8];
    std::snprintf(tail, sizeof(tail), "*%02X", nmea::checksum(body));
    return nmea::parse_sentence("$" + body + tail);
  };
  CHECK_FALSE(with_counts("1", "08").error);
  const auto huge = with_counts("1", "444444444444444444444444444444444444444444");
  REQUIRE(huge.error);
  CHECK(*huge.error == nmea::SentenceError::kMalformed);
  CHECK(huge.detail == "GGA satellites");
  const auto fractional = with_counts("1.5", "08");
  REQUIRE(fractional.error);
  CHECK(fractional.detail == "GGA fix quality");
  CHECK(with_counts("-1", "08").error);
  CHECK(with_counts("1", "-3").error);
}

TEST_CASE("a stream split at arbitrary bytes gives the same sentences", "[ingest][nmea]") {
  const std::string text =
      "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n"
      "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n"
      "$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\r\n";
  nmea::NmeaStream stream;
  std::size_t count = 0;
  for (std::size_t i = 0; i < text.size(); i += 7) {
    stream.feed(std::string_view(text).substr(i, 7), [&](const nmea::Sentence&) { ++count; });
  }
  CHECK(count == 3);
  CHECK(stream.counters().bad_checksum == 0);
}

TEST_CASE("an epoch of GGA, RMC and VTG becomes one fix with the receiver's UTC time", "[ingest][nmea]") {
  nmea::NmeaCounters counters;
  nmea::FixAssembler assembler;
  const auto parse = [](const char* line) { return *nmea::parse_sentence(line).sentence; };
  CHECK(assembler.add(parse("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47"), 0, counters)
            .empty());
  CHECK(assembler
            .add(parse("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A"), 0, counters)
            .empty());
  const auto fixes = assembler.add(parse("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48"), 0, counters);
  REQUIRE(fixes.size() == 1);
  const auto& fix = fixes[0];
  CHECK(*fix.sensor_time_ns == 764426119LL * kNsPerS);
  CHECK(fix.fix.satellites == 8);
  CHECK(fix.fix.valid);
  CHECK(fix.fix.true_heading_deg == Approx(54.7));  // VTG preferred over RMC's course
  CHECK(fix.fix.magnetic_heading_deg == Approx(34.4));
  CHECK(fix.fix.ground_speed_mps == Approx(10.2 / 3.6));
  CHECK(fix.fix.altitude_m == Approx(545.4));
}

TEST_CASE("GGA without RMC takes the date from the receive clock, across midnight", "[ingest][nmea]") {
  nmea::AssemblerOptions options;
  options.expected_kinds = nmea::kGga;
  nmea::FixAssembler assembler(options);
  nmea::NmeaCounters counters;
  const auto gga =
      *nmea::parse_sentence("$GNGGA,235959.50,5230.1234567,N,01322.7654321,W,2,12,0.8,35.2,M,41.0,M,,*5B")
           .sentence;
  // Received 0.7 s after midnight of day 20000: the fix belongs to day 19999.
  const std::int64_t midnight = 20000LL * 86400 * kNsPerS;
  const auto fixes = assembler.add(gga, midnight + 700'000'000, counters);
  REQUIRE(fixes.size() == 1);
  CHECK(*fixes[0].sensor_time_ns == midnight - 500'000'000);
}

TEST_CASE("generated sentences parse back to the fix", "[ingest][nmea]") {
  usvt::GpsFix fix;
  fix.stamp_ns = 1'700'000'123'456'000'000;  // whole milliseconds
  fix.latitude_deg = -33.8567844;
  fix.longitude_deg = 151.2152967;
  fix.altitude_m = 12.25;
  fix.satellites = 9;
  fix.true_heading_deg = 270.125;
  fix.magnetic_heading_deg = 257.5;
  fix.ground_speed_mps = 3.25;
  nmea::NmeaStream stream;
  nmea::FixAssembler assembler;
  std::vector<nmea::TimedFix> fixes;
  stream.feed(nmea::format_fix(fix), [&](const nmea::Sentence& s) {
    for (auto& f : assembler.add(s, 0, stream.counters()))
      fixes.push_back(f);
  });
  CHECK(stream.counters().sentences == 3);
  REQUIRE(fixes.size() == 1);
  const auto& got = fixes[0];
  CHECK(*got.sensor_time_ns == fix.stamp_ns);
  CHECK(got.fix.latitude_deg == Approx(fix.latitude_deg).margin(1e-8));
  CHECK(got.fix.longitude_deg == Approx(fix.longitude_deg).margin(1e-8));
  CHECK(got.fix.altitude_m == Approx(fix.altitude_m));
  CHECK(got.fix.satellites == 9);
  CHECK(got.fix.true_heading_deg == Approx(fix.true_heading_deg).margin(1e-3));
  CHECK(got.fix.magnetic_heading_deg == Approx(fix.magnetic_heading_deg).margin(1e-3));
  CHECK(got.fix.ground_speed_mps == Approx(fix.ground_speed_mps).margin(1e-3));
  CHECK(got.fix.valid);

  SECTION("an invalid fix is flagged in both GGA and RMC") {
    fix.valid = false;
    nmea::FixAssembler a2;
    nmea::NmeaStream s2;
    std::vector<nmea::TimedFix> out;
    s2.feed(nmea::format_fix(fix), [&](const nmea::Sentence& s) {
      for (auto& f : a2.add(s, 0, s2.counters()))
        out.push_back(f);
    });
    REQUIRE(out.size() == 1);
    CHECK_FALSE(out[0].fix.valid);
  }
}
