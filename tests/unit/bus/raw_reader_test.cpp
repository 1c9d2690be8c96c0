// Discovery and raw-sample reading over a real bus: a writer of a compiled type in one participant, the
// generic reader in another (same process, domain 31).

#include <dds/dds.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include "health.h"
#include "test_support.hpp"
#include "usvt/bus/cdr.hpp"
#include "usvt/bus/discovery.hpp"
#include "usvt/bus/reader.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/participant.hpp"

namespace {

constexpr dds_domainid_t kDomain = 31;

// Blocks until `writer` has a matched reader (or fails the test after 10 s).
void wait_matched(dds_entity_t writer) {
  REQUIRE(dds_set_status_mask(writer, DDS_PUBLICATION_MATCHED_STATUS) == DDS_RETCODE_OK);
  const dds_entity_t waitset = dds_create_waitset(DDS_CYCLONEDDS_HANDLE);
  REQUIRE(dds_waitset_attach(waitset, writer, 0) == DDS_RETCODE_OK);
  const dds_time_t deadline = dds_time() + DDS_SECS(10);
  dds_publication_matched_status_t status{};
  while (dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK && status.current_count == 0 &&
         dds_time() < deadline)
    (void)dds_waitset_wait_until(waitset, nullptr, 0, deadline);
  (void)dds_delete(waitset);
  REQUIRE(status.current_count > 0);
}

}  // namespace

TEST_CASE("a writer of a compiled type is discovered and read raw by a generic reader", "[bus][reader]") {
  auto publisher = usvt::dds::Participant::create({kDomain, usvt::test::loopback_config()});
  REQUIRE(publisher);
  auto spy = usvt::dds::Participant::create({kDomain, ""});  // joins the domain created above
  REQUIRE(spy);

  const dds_entity_t topic =
      dds_create_topic(publisher->handle(), &usvt_msg_StageHealth_desc, "bus_raw/health", nullptr, nullptr);
  REQUIRE(topic > 0);
  const dds_entity_t writer = dds_create_writer(publisher->handle(), topic, nullptr, nullptr);
  REQUIRE(writer > 0);

  auto discovery = usvt::bus::Discovery::create(spy->handle());
  REQUIRE(discovery);
  auto endpoint = discovery->wait_for_topic("bus_raw/health", DDS_SECS(10));
  INFO(endpoint.status().to_string());
  REQUIRE(endpoint);
  CHECK(endpoint->is_writer);
  CHECK(endpoint->type_name == "usvt::msg::StageHealth");
  CHECK(endpoint->qos.reliability == usvt::bus::Reliability::kReliable);
  REQUIRE(endpoint->type_info != nullptr);

  SECTION("the publishing participant carries this process's pid and name") {
    REQUIRE(discovery->participants().count(endpoint->participant_guid) == 1);
    const auto& info = discovery->participants().at(endpoint->participant_guid);
    CHECK(info.pid == getpid());
    CHECK_THAT(info.process_name, Catch::Contains("usvt_bus_tests"));
    CHECK_FALSE(info.host.empty());
    const auto topics = discovery->topics();
    bool listed = false;
    for (const auto& t : topics)
      if (t.name == "bus_raw/health") listed = t.writers == 1 && t.type_names.size() == 1;
    CHECK(listed);
  }

  SECTION("samples arrive as raw CDR with their source timestamps") {
    auto reader =
        usvt::bus::RawReader::create(spy->handle(), *endpoint, discovery->endpoints_of("bus_raw/health"));
    INFO(reader.status().to_string());
    REQUIRE(reader);
    CHECK(reader->type()->name == "usvt::msg::StageHealth");
    CHECK(reader->qos().reliability == usvt::bus::Reliability::kReliable);
    wait_matched(writer);

    const dds_time_t base = 1700000000000000000LL;
    for (std::uint32_t i = 1; i <= 3; ++i) {
      usvt_msg_StageHealth sample{};
      std::snprintf(sample.stage, sizeof(sample.stage), "stage-%u", i);
      sample.pid = i;
      sample.processed = 10 * i;
      REQUIRE(dds_write_ts(writer, &sample, base + i) == DDS_RETCODE_OK);
    }
    std::vector<usvt::bus::RawSample> samples;
    const dds_time_t deadline = dds_time() + DDS_SECS(10);
    while (samples.size() < 3 && dds_time() < deadline) {
      auto ready = reader->wait(DDS_SECS(1));
      REQUIRE(ready);
      auto taken = reader->take(samples);
      REQUIRE(taken);
    }
    REQUIRE(samples.size() == 3);
    for (std::uint32_t i = 1; i <= 3; ++i) {
      const auto& raw = samples[i - 1];
      CHECK(raw.valid_data);
      CHECK(raw.source_timestamp_ns == base + i);
      auto encapsulation = usvt::bus::parse_encapsulation(raw.bytes.data(), raw.bytes.size());
      REQUIRE(encapsulation);
      auto value = usvt::bus::decode_cdr(raw.bytes.data(), raw.bytes.size(), *reader->type());
      INFO(value.status().to_string());
      REQUIRE(value);
      CHECK(value->find("stage")->text == "stage-" + std::to_string(i));
      CHECK(value->find("pid")->uint_value == i);
      CHECK(value->find("processed")->uint_value == 10 * i);
      CHECK(value->find("state")->text == "STAGE_STARTING");
    }
  }
}

TEST_CASE("an unknown topic times out with an error naming topic and domain", "[bus][reader]") {
  auto spy = usvt::dds::Participant::create({kDomain, usvt::test::loopback_config()});
  REQUIRE(spy);
  usvt::bus::RawReaderOptions options;
  options.discovery_timeout = DDS_MSECS(300);
  auto reader = usvt::bus::RawReader::create(spy->handle(), "bus_raw/nobody", options);
  REQUIRE_FALSE(reader);
  CHECK(reader.status().code() == usvt::StatusCode::kTimeout);
  CHECK_THAT(reader.status().message(), Catch::Contains("bus_raw/nobody") && Catch::Contains("domain 31"));
}

TEST_CASE("a waitset attached to discovery wakes on a new reader, whose type make_topic writes with",
          "[bus][discovery]") {
  auto tool = usvt::dds::Participant::create({kDomain, usvt::test::loopback_config()});
  REQUIRE(tool);
  auto discovery = usvt::bus::Discovery::create(tool->handle());
  REQUIRE(discovery);
  auto waitset = usvt::dds::WaitSet::create(*tool);
  REQUIRE(waitset);
  constexpr dds_attach_t kNews = 7;
  REQUIRE(discovery->attach(*waitset, kNews).is_ok());

  SECTION("wake() ends a wait at once") {
    waitset->wake();
    auto woken = waitset->wait(std::chrono::seconds(10));
    REQUIRE(woken);
    CHECK(std::find(woken->begin(), woken->end(), usvt::dds::WaitSet::kWakeId) != woken->end());
  }

  SECTION("a reader on the bus is found by waiting, and make_topic gives its topic a matching writer") {
    auto peer = usvt::dds::Participant::create({kDomain, ""});
    REQUIRE(peer);
    const dds_entity_t topic =
        dds_create_topic(peer->handle(), &usvt_msg_StageHealth_desc, "bus_attach/health", nullptr, nullptr);
    REQUIRE(topic > 0);
    const dds_entity_t reader = dds_create_reader(peer->handle(), topic, nullptr, nullptr);
    REQUIRE(reader > 0);
    const dds_time_t deadline = dds_time() + DDS_SECS(10);
    const usvt::bus::EndpointInfo* found = nullptr;
    while (found == nullptr && dds_time() < deadline) {
      auto woken = waitset->wait(std::chrono::seconds(10));
      REQUIRE(woken);
      REQUIRE(discovery->poll());
      for (const auto& [guid, endpoint] : discovery->endpoints())
        if (endpoint.topic == "bus_attach/health" && !endpoint.is_writer) found = &endpoint;
    }
    REQUIRE(found != nullptr);
    REQUIRE(found->type_info != nullptr);
    auto made = usvt::bus::make_topic(tool->handle(), *found, dds_time() + DDS_SECS(5));
    INFO(made.status().to_string());
    REQUIRE(made);
    const dds_entity_t writer = dds_create_writer(tool->handle(), made->handle(), nullptr, nullptr);
    REQUIRE(writer > 0);
    wait_matched(writer);

    usvt::bus::EndpointInfo untyped = *found;
    untyped.type_info.reset();
    auto refused = usvt::bus::make_topic(tool->handle(), untyped, dds_time());
    REQUIRE_FALSE(refused);
    CHECK(refused.status().code() == usvt::StatusCode::kUnsupported);
    CHECK_THAT(refused.status().message(), Catch::Contains("bus_attach/health"));
  }
}
