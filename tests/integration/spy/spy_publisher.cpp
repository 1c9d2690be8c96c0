// Publishes probe::nested::Reading samples on "probe/reading" at 20 Hz until killed.
// Usage: usvt_test_spy_publisher <domain> <cyclone-config>
// Sample i: id i, label "probe-<i>", mood i%3, where (i/2, -i), trail of i%4 points (k, 2k), gains (1.5,
// 2.5, i), codes (i, -i), flag i odd.

#include <dds/dds.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "spy_probe.h"
#include "usvt/dds/participant.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <domain> <cyclone-config>\n", argv[0]);
    return 2;
  }
  auto participant =
      usvt::dds::Participant::create({static_cast<dds_domainid_t>(std::atoi(argv[1])), std::string(argv[2])});
  if (!participant) {
    std::fprintf(stderr, "%s\n", participant.status().to_string().c_str());
    return 1;
  }
  const dds_entity_t topic =
      dds_create_topic(participant->handle(), &probe_nested_Reading_desc, "probe/reading", nullptr, nullptr);
  const dds_entity_t writer =
      topic > 0 ? dds_create_writer(participant->handle(), topic, nullptr, nullptr) : topic;
  if (writer < 0) {
    std::fprintf(stderr, "writer: %s\n", dds_strretcode(writer));
    return 1;
  }
  for (std::uint32_t i = 1;; ++i) {
    std::vector<probe_nested_Point> trail;
    for (std::uint32_t k = 0; k < i % 4; ++k)
      trail.push_back({static_cast<double>(k), 2.0 * k});
    std::vector<int16_t> codes{static_cast<int16_t>(i), static_cast<int16_t>(-static_cast<int>(i))};
    probe_nested_Reading sample{};
    sample.id = i;
    std::snprintf(sample.label, sizeof(sample.label), "probe-%u", i);
    sample.mood = static_cast<probe_nested_Mood>(i % 3);
    sample.where = {i / 2.0, -static_cast<double>(i)};
    sample.trail = {static_cast<uint32_t>(trail.size()), static_cast<uint32_t>(trail.size()), trail.data(),
                    false};
    sample.gains[0] = 1.5f;
    sample.gains[1] = 2.5f;
    sample.gains[2] = static_cast<float>(i);
    sample.codes = {2, 2, codes.data(), false};
    sample.flag = (i % 2) == 1;
    sample.stamp_ns = dds_time();
    if (dds_write(writer, &sample) != DDS_RETCODE_OK) return 1;
    dds_sleepfor(DDS_MSECS(50));  // the publication rate, not a synchronisation
  }
}
