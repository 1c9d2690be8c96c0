#include <catch2/catch.hpp>

#include <thread>

#include "test_support.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/entity.hpp"
#include "usvt/dds/types.hpp"

using namespace usvt::dds;  // NOLINT(google-build-using-namespace): test file

namespace {

Participant make_participant(dds_domainid_t domain) {
  auto p = Participant::create({domain, usvt::test::loopback_config()});
  REQUIRE(p);
  return std::move(*p);
}

usvt_msg_EndOfSequence marker(std::uint32_t frame) {
  usvt_msg_EndOfSequence m{};
  copy_string(m.sequence_name, "qos");
  m.last_frame = frame;
  return m;
}

}  // namespace

TEST_CASE("lockstep writer blocks instead of dropping when the reader is full", "[dds][qos]") {
  auto participant = make_participant(1);
  auto topic = Topic<usvt_msg_EndOfSequence>::create(participant, "test/lockstep");
  REQUIRE(topic);
  // The queue bound of a lockstep reader is never below kLockstepMinSamples; ask for the least.
  constexpr int kQueue = kLockstepMinSamples;
  constexpr std::uint32_t kSamples = 3 * kQueue;
  auto reader = Reader<usvt_msg_EndOfSequence>::create(participant, *topic, QosProfile::kLockstep, kQueue);
  REQUIRE(reader);
  auto writer = Writer<usvt_msg_EndOfSequence>::create(participant, *topic, QosProfile::kLockstep);
  REQUIRE(writer);
  REQUIRE(writer->wait_for_readers(1, std::chrono::seconds(10)).is_ok());

  // Fill the reader's queue, then a raw write must time out (block) rather than succeed by dropping.
  for (std::uint32_t i = 1; i <= kQueue; ++i) {
    const auto m = marker(i);
    REQUIRE(dds_write(writer->handle(), &m) == DDS_RETCODE_OK);
  }
  const auto blocked = marker(kQueue + 1);
  CHECK(dds_write(writer->handle(), &blocked) == DDS_RETCODE_TIMEOUT);

  // With a consumer draining, Writer::write retries until every sample is delivered, in order.
  std::vector<std::uint32_t> received;
  std::thread consumer([&] {
    auto ws = WaitSet::create(participant);
    REQUIRE(ws);
    REQUIRE(ws->attach_reader(reader->handle(), 1).is_ok());
    while (received.size() < kSamples) {
      auto woke = ws->wait(std::chrono::seconds(10));
      REQUIRE(woke);
      REQUIRE_FALSE(woke->empty());
      std::vector<Owned<usvt_msg_EndOfSequence>> samples;
      REQUIRE(reader->take(samples, 2));
      for (auto& s : samples)
        received.push_back(s->last_frame);
    }
  });
  for (std::uint32_t i = kQueue + 1; i <= kSamples; ++i)
    REQUIRE(writer->write(marker(i)).is_ok());
  consumer.join();
  REQUIRE(received.size() == kSamples);
  for (std::uint32_t i = 0; i < kSamples; ++i)
    CHECK(received[i] == i + 1);
}

TEST_CASE("latched sample reaches a reader that joins later", "[dds][qos]") {
  auto participant = make_participant(2);
  auto topic = Topic<usvt_msg_Calibration>::create(participant, "test/latched");
  REQUIRE(topic);
  auto writer = Writer<usvt_msg_Calibration>::create(participant, *topic, QosProfile::kLatched);
  REQUIRE(writer);
  usvt::Calibration calib;
  calib.image_width_px = 1920;
  calib.image_height_px = 1080;
  calib.camera_matrix = {1000, 0, 960, 0, 1000, 540, 0, 0, 1};
  usvt_msg_Calibration old_msg, msg;
  to_message(calib, "camera0", 1, old_msg);
  REQUIRE(writer->write(old_msg).is_ok());
  to_message(calib, "camera0", 2, msg);
  REQUIRE(writer->write(msg).is_ok());

  auto late = Reader<usvt_msg_Calibration>::create(participant, *topic, QosProfile::kLatched);
  REQUIRE(late);
  auto ws = WaitSet::create(participant);
  REQUIRE(ws);
  REQUIRE(ws->attach_reader(late->handle(), 7).is_ok());
  std::vector<Owned<usvt_msg_Calibration>> samples;
  while (samples.empty()) {
    auto woke = ws->wait(std::chrono::seconds(10));
    REQUIRE(woke);
    REQUIRE_FALSE(woke->empty());
    REQUIRE(late->take(samples));
  }
  REQUIRE(samples.size() == 1);  // keep last 1: only the newest revision
  CHECK(samples[0]->revision == 2);
  CHECK(samples[0]->image_width_px == 1920);
  CHECK(samples[0]->camera_matrix[2] == 960.0);
}

TEST_CASE("QoS profile names parse and unknown names are rejected", "[dds][qos]") {
  CHECK(*parse_qos_profile("lockstep") == QosProfile::kLockstep);
  CHECK(*parse_qos_profile("latched") == QosProfile::kLatched);
  const auto bad = parse_qos_profile("fast");
  REQUIRE_FALSE(bad);
  CHECK(bad.status().message().find("'fast'") != std::string::npos);
}

TEST_CASE("sensor profile is best effort keep-last", "[dds][qos]") {
  const auto qos = make_qos(QosProfile::kSensor, 3);
  dds_reliability_kind_t kind;
  dds_duration_t blocking;
  REQUIRE(dds_qget_reliability(qos.get(), &kind, &blocking));
  CHECK(kind == DDS_RELIABILITY_BEST_EFFORT);
  dds_history_kind_t history;
  int32_t depth = 0;
  REQUIRE(dds_qget_history(qos.get(), &history, &depth));
  CHECK(history == DDS_HISTORY_KEEP_LAST);
  CHECK(depth == 3);
}

TEST_CASE("DDS errors carry the return code text", "[dds]") {
  const auto s = dds_error(DDS_RETCODE_BAD_PARAMETER, "create writer on 'x'");
  CHECK(s.code() == usvt::StatusCode::kDdsError);
  CHECK(s.message() == "create writer on 'x': Bad Parameter");
}

TEST_CASE("invalid configuration is a clear error", "[dds]") {
  auto p = Participant::create(
      {3, "<CycloneDDS><Domain><General><NoSuchElement/></General></Domain></CycloneDDS>"});
  REQUIRE_FALSE(p);
  CHECK(p.status().code() == usvt::StatusCode::kDdsError);
  CHECK(p.status().message().find("create domain 3") != std::string::npos);
}
