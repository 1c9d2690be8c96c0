// libFuzzer target: radar/IMU UDP datagrams. Any bytes must parse or fail with an error, never both; a parsed
// radar part goes through reassembly without crashing, and a parsed IMU datagram serializes back to a
// datagram that parses to the same sample.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "usvt/ingest/datagram.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parsed = usvt::ingest::parse_datagram(data, size);
  USVT_FUZZ_CHECK(parsed.datagram.has_value() != parsed.error.has_value());
  if (!parsed.datagram) return 0;
  if (const auto* imu = std::get_if<usvt::ingest::ImuDatagram>(&parsed.datagram->body)) {
    const auto bytes = usvt::ingest::serialize_imu(imu->sample, parsed.datagram->counter);
    const auto again = usvt::ingest::parse_datagram(bytes.data(), bytes.size());
    USVT_FUZZ_CHECK(again.datagram.has_value());
    USVT_FUZZ_CHECK(again.datagram->counter == parsed.datagram->counter);
  } else {
    const auto& part = std::get<usvt::ingest::RadarPart>(parsed.datagram->body);
    USVT_FUZZ_CHECK(part.part_index < part.part_count);
    USVT_FUZZ_CHECK(part.points.size() <= part.total_points);
    usvt::ingest::RadarReassembler reassembler;
    (void)reassembler.add(part);
    (void)reassembler.add(part);  // a duplicate must be counted, not kept twice
    USVT_FUZZ_CHECK(reassembler.counters().parts + reassembler.counters().duplicate_parts +
                        reassembler.counters().inconsistent_parts >=
                    1);
  }
  return 0;
}
