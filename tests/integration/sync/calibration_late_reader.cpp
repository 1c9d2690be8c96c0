// A stage that joins late: subscribes to usvt/calibration (latched QoS), waits for the writer to match and
// for the data, and writes what it got.
//   usvt_test_calibration_late_reader DOMAIN DDS_CONFIG OUT_PREFIX
// Writes OUT_PREFIX.yaml (the received calibration) and OUT_PREFIX.txt ("samples N", "revision R",
// "match_to_data_ms T"). Exit 0 when a sample arrived, 1 on a timeout or DDS error, 2 on bad arguments.

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/dds/types.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DOMAIN DDS_CONFIG OUT_PREFIX\n", argv[0]);
    return 2;
  }
  namespace dds = usvt::dds;
  const auto domain = static_cast<dds_domainid_t>(std::stoul(argv[1]));
  const std::string prefix = argv[3];
  constexpr std::chrono::seconds kTimeout{20};

  auto participant = dds::Participant::create({domain, argv[2]});
  if (!participant) {
    std::fprintf(stderr, "%s\n", participant.status().to_string().c_str());
    return 1;
  }
  auto topic = dds::Topic<usvt_msg_Calibration>::create(*participant, dds::topics::kCalibration);
  if (!topic) return 1;
  auto reader = dds::Reader<usvt_msg_Calibration>::create(*participant, *topic, dds::QosProfile::kLatched);
  auto waitset = dds::WaitSet::create(*participant);
  if (!reader || !waitset || !waitset->attach_reader(reader->handle(), 1).is_ok()) return 1;

  if (auto s = reader->wait_for_writers(1, kTimeout); !s.is_ok()) {
    std::fprintf(stderr, "no calibration writer matched: %s\n", s.to_string().c_str());
    return 1;
  }
  const auto matched = std::chrono::steady_clock::now();
  std::vector<dds::Owned<usvt_msg_Calibration>> samples;
  while (samples.empty()) {
    const auto left = kTimeout - (std::chrono::steady_clock::now() - matched);
    if (left <= std::chrono::seconds(0)) {
      std::fprintf(stderr, "matched, but no calibration within %lld s\n",
                   static_cast<long long>(kTimeout.count()));
      return 1;
    }
    auto woke = waitset->wait(std::chrono::duration_cast<std::chrono::milliseconds>(left));
    if (!woke) return 1;
    if (!reader->take(samples)) return 1;
  }
  const double match_to_data_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - matched).count();

  const usvt::Calibration calib = dds::from_message(samples.back().get());
  if (auto s = usvt::dataset::write_calibration_yaml(prefix + ".yaml", calib); !s.is_ok()) {
    std::fprintf(stderr, "%s\n", s.to_string().c_str());
    return 1;
  }
  std::FILE* f = std::fopen((prefix + ".txt").c_str(), "w");
  if (f == nullptr) return 1;
  std::fprintf(f, "samples %zu\nrevision %llu\nmatch_to_data_ms %.3f\n", samples.size(),
               static_cast<unsigned long long>(samples.back()->revision), match_to_data_ms);
  std::fclose(f);
  return 0;
}
