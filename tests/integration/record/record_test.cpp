// usvt-record / usvt-play against the test publisher over real DDS (domains 34-36).
#include <dds/ddsi/ddsi_serdata.h>
#include <signal.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/dds/types.hpp"
#include "usvt/mcap/reader.hpp"

namespace {

const std::string kRecord = usvt::test::binary_path("services/tools/record/usvt-record");
const std::string kPlay = usvt::test::binary_path("services/tools/record/usvt-play");
const std::string kPublisher = usvt::test::binary_path("tests/integration/record/usvt_test_record_publisher");
constexpr int kPoints = 300;

std::string out_path(const std::string& name) {
  return usvt::test::binary_path("tests/integration/record/" + name);
}

// Runs the publisher (count ticks at rate_hz) while the recorder records everything; returns the recorder,
// still running, for the caller to stop or kill.
std::unique_ptr<usvt::test::ChildProcess> record_publisher_run(int domain, const std::string& file, int count,
                                                               int rate_hz) {
  std::remove(file.c_str());
  const std::string d = std::to_string(domain);
  auto recorder = std::make_unique<usvt::test::ChildProcess>(
      kRecord, std::vector<std::string>{"--all", "--out", file, "--domain", d, "--dds-config",
                                        usvt::test::loopback_config(), "--log-level", "warn"});
  usvt::test::ChildProcess publisher(kPublisher, {d, usvt::test::loopback_config(), std::to_string(count),
                                                  std::to_string(rate_hz), std::to_string(kPoints), "0"});
  REQUIRE(publisher.wait(60000) == 0);
  return recorder;
}

std::map<std::string, std::vector<std::vector<std::uint8_t>>> messages_by_topic(const std::string& file) {
  auto reader = usvt::mcap::Reader::open(file);
  REQUIRE(reader);
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> out;
  usvt::mcap::ReadReport report;
  REQUIRE(reader
              ->read_messages(
                  {},
                  [&](const usvt::mcap::Channel& c, const usvt::mcap::Message& m) {
                    out[c.topic].push_back(m.data);
                    return true;
                  },
                  report)
              .is_ok());
  CHECK(report.issues.empty());
  return out;
}

}  // namespace

TEST_CASE("the recorder records every topic of any type and info counts them", "[record]") {
  const std::string file = out_path("all.mcap");
  auto recorder = record_publisher_run(34, file, 60, 60);
  recorder->signal(SIGINT);
  REQUIRE(recorder->wait(20000) == 0);
  const auto info = usvt::mcap::inspect(file);
  REQUIRE(info);
  CHECK(info->indexed);
  std::map<std::string, usvt::mcap::TopicInfo> topics;
  for (const auto& t : info->topics)
    topics[t.topic] = t;
  CHECK(topics["usvt/radar/scan"].messages == 60);
  CHECK(topics["usvt/radar/scan"].schema_name == "usvt::msg::RadarScan");
  CHECK(topics["usvt/health"].messages == 6);
  CHECK(topics["usvt/track/tracks"].messages == 30);
  CHECK(topics["usvt/calibration"].messages ==
        1);  // latched: arrives though written before the recorder matched
  REQUIRE(info->metadata.size() == 1);
  CHECK(info->metadata[0].name == "usvt.recording");
  CHECK(info->metadata[0].entries.count("host") == 1);
  CHECK(info->metadata[0].entries.at("usvt_version") == "0.1.0");
  const auto messages = messages_by_topic(file);
  REQUIRE(messages.at("usvt/radar/scan").size() == 60);
  // Every scan carries its 300 points of 44 bytes: the payload is the whole sample, not a truncated copy.
  for (const auto& scan : messages.at("usvt/radar/scan"))
    CHECK(scan.size() > static_cast<std::size_t>(kPoints) * 40);
  usvt::test::ChildProcess info_tool(kRecord, {"info", file});
  CHECK(info_tool.wait(20000) == 0);
}

TEST_CASE("the recorder stores XCDR1 and play writes back the bytes received from the wire", "[record]") {
  // Two recorders of one run: the default one (XCDR2 samples stored as XCDR1) and --cdr wire (as received).
  const std::string file = out_path("play.mcap");
  const std::string wire_file = out_path("play_wire.mcap");
  std::remove(file.c_str());
  std::remove(wire_file.c_str());
  const std::string d = "35";
  const std::string config = usvt::test::loopback_config();
  {
    usvt::test::ChildProcess recorder(
        kRecord, {"--all", "--out", file, "--domain", d, "--dds-config", config, "--log-level", "warn"});
    usvt::test::ChildProcess wire(kRecord, {"--all", "--out", wire_file, "--cdr", "wire", "--domain", d,
                                            "--dds-config", config, "--log-level", "warn"});
    // 1001-byte images: a payload that needs end padding.
    usvt::test::ChildProcess publisher(kPublisher,
                                       {d, config, "40", "60", std::to_string(kPoints), "1001", "2"});
    REQUIRE(publisher.wait(60000) == 0);
    recorder.signal(SIGINT);
    wire.signal(SIGINT);
    REQUIRE(recorder.wait(20000) == 0);
    REQUIRE(wire.wait(20000) == 0);
  }
  const auto recorded = messages_by_topic(file);
  const auto received = messages_by_topic(wire_file);
  const std::vector<std::pair<std::string, const dds_topic_descriptor_t*>> wanted = {
      {"usvt/radar/scan", &usvt_msg_RadarScan_desc},
      {"usvt/health", &usvt_msg_StageHealth_desc},
      {"usvt/camera/image", &usvt_msg_CameraImage_desc}};
  for (const auto& [name, desc] : wanted) {
    INFO(name);
    REQUIRE(recorded.at(name).size() == received.at(name).size());
    REQUIRE(!recorded.at(name).empty());
    CHECK(recorded.at(name)[0][1] == 0x01);  // CDR_LE: XCDR1
    CHECK(received.at(name)[0][1] == 0x09);  // D_CDR2_LE: what Cyclone sends for @appendable types
  }
  auto participant = usvt::dds::Participant::create({35, config});
  REQUIRE(participant);
  std::map<std::string, usvt::dds::Entity> readers;
  std::vector<usvt::dds::Entity> topics;
  for (const auto& [name, desc] : wanted) {
    topics.emplace_back(dds_create_topic(participant->handle(), desc, name.c_str(), nullptr, nullptr));
    REQUIRE(topics.back().valid());
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    readers[name] =
        usvt::dds::Entity(dds_create_reader(participant->handle(), topics.back().handle(), qos, nullptr));
    dds_delete_qos(qos);
    REQUIRE(readers[name].valid());
  }
  usvt::test::ChildProcess player(
      kPlay, {file, "--topics", "usvt/radar/scan,usvt/health,usvt/camera/image", "--lockstep", "--domain", d,
              "--dds-config", config, "--discovery", "2", "--wait-readers", "10"});
  REQUIRE(player.wait(60000) == 0);
  for (const auto& [name, desc] : wanted) {
    std::vector<std::vector<std::uint8_t>> got;
    ddsi_serdata* sds[16];
    dds_sample_info_t infos[16];
    dds_return_t n = 0;
    while ((n = dds_takecdr(readers[name].handle(), sds, 16, infos, DDS_ANY_STATE)) > 0) {
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          std::vector<std::uint8_t> bytes(ddsi_serdata_size(sds[i]));
          ddsi_serdata_to_ser(sds[i], 0, bytes.size(), bytes.data());
          got.push_back(std::move(bytes));
        }
        ddsi_serdata_unref(sds[i]);
      }
    }
    INFO(name);
    REQUIRE(got.size() == received.at(name).size());
    for (std::size_t i = 0; i < got.size(); ++i)
      CHECK(got[i] == received.at(name)[i]);
  }
}

TEST_CASE("after kill -9 of the recorder, recover keeps everything but the last second", "[record]") {
  const std::string file = out_path("killed.mcap");
  const std::string fixed = out_path("killed_recovered.mcap");
  constexpr int kRateHz = 30;
  constexpr int kCount = 120;  // 4 s
  auto recorder = record_publisher_run(36, file, kCount, kRateHz);
  recorder->signal(SIGKILL);  // while the last chunk is still open
  recorder->wait(20000);
  auto damaged = usvt::mcap::Reader::open(file);
  REQUIRE(damaged);
  CHECK_FALSE(damaged->has_summary());
  const auto result = usvt::mcap::recover(file, fixed);
  REQUIRE(result);
  const auto info = usvt::mcap::inspect(fixed);
  REQUIRE(info);
  REQUIRE(info->indexed);
  std::uint64_t radar = 0;
  for (const auto& t : info->topics) {
    if (t.topic == "usvt/radar/scan") radar = t.messages;
  }
  const double lost_s = static_cast<double>(kCount - static_cast<int>(radar)) / kRateHz;
  WARN("kill -9 after " << kCount << " radar scans at " << kRateHz << " Hz: recovered " << radar << ", lost "
                        << (kCount - static_cast<int>(radar)) << " (" << lost_s << " s of data)");
  CHECK(radar > 0);
  CHECK(lost_s <= 1.1);  // one chunk of at most 1 s, plus one tick of scheduling
}
