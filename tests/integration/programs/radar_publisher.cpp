// Test peer: publishes one seeded radar scan (lockstep QoS) once a reader is matched, then waits for the
// reader to acknowledge it. Usage: usvt_test_radar_publisher DOMAIN CONFIG SEED POINTS
#include <cstdlib>
#include <string>

#include "test_support.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/convert.hpp"

int main(int argc, char** argv) {
  if (argc != 5) return 2;
  usvt::log::init("radar_publisher");
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const auto seed = std::strtoull(argv[3], nullptr, 10);
  const auto points = std::strtoull(argv[4], nullptr, 10);
  auto participant = usvt::dds::Participant::create({domain, argv[2]});
  if (!participant) return 3;
  auto topic = usvt::dds::Topic<usvt_msg_RadarScan>::create(*participant, usvt::dds::topics::kRadarScan);
  if (!topic) return 4;
  auto writer =
      usvt::dds::Writer<usvt_msg_RadarScan>::create(*participant, *topic, usvt::dds::QosProfile::kLockstep);
  if (!writer) return 5;
  if (!writer->wait_for_readers(1, std::chrono::seconds(20)).is_ok()) return 6;
  const usvt::RadarScan scan = usvt::test::make_radar_scan(seed, points);
  usvt::dds::RadarScanMessage message;
  usvt::dds::to_message(scan, {1, 42}, message);
  if (!writer->write(message.msg).is_ok()) return 7;
  // Exit only after the reader acknowledged, so deleting the writer cannot lose the sample.
  if (dds_wait_for_acks(writer->handle(), DDS_SECS(20)) != DDS_RETCODE_OK) return 8;
  return 0;
}
