#pragma once
// Who is on the bus: participants and endpoints from the DDS built-in topics (DCPSParticipant,
// DCPSPublication, DCPSSubscription), with the QoS and type information each endpoint announced.

#include <dds/dds.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/entity.hpp"

namespace usvt::bus {

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal, kTransient, kPersistent };
enum class HistoryKind { kKeepLast, kKeepAll };

struct QosSummary {
  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  HistoryKind history = HistoryKind::kKeepLast;
  std::int32_t depth = 1;  // keep-last only
};
// "reliable transient-local keep-last(1)"
[[nodiscard]] std::string to_string(const QosSummary& qos);
[[nodiscard]] const char* to_string(Reliability reliability);
[[nodiscard]] const char* to_string(Durability durability);

struct ParticipantInfo {
  std::string guid;  // "0110abcd:...": 4 groups of 8 hex digits
  std::string host;  // __Hostname property, empty if not announced
  std::string process_name;
  std::int64_t pid = -1;  // -1 if not announced
};

struct EndpointInfo {
  std::string guid;
  std::string participant_guid;
  std::string topic;
  std::string type_name;
  bool is_writer = false;
  QosSummary qos;
  // XTypes type information the endpoint announced; null for endpoints of non-XTypes peers.
  std::shared_ptr<const dds_typeinfo_t> type_info;
};

struct TopicInfo {
  std::string name;
  std::vector<std::string> type_names;  // normally one; more means a type conflict on the bus
  std::size_t writers = 0;
  std::size_t readers = 0;
  std::vector<QosSummary> writer_qos;  // distinct
  std::vector<QosSummary> reader_qos;  // distinct
};

// Keeps the set of remote participants and endpoints up to date; the participant it is created on (and its
// own endpoints) are left out. Not thread-safe.
class Discovery {
 public:
  // Fails with kDdsError when the built-in readers cannot be created.
  static Expected<Discovery> create(dds_entity_t participant);

  // Takes whatever the built-in topics delivered; returns the number of changes (new, updated, gone).
  [[nodiscard]] Expected<std::size_t> poll();
  // Blocks until a built-in topic has news or `timeout` passes, then polls. Returns the number of changes.
  [[nodiscard]] Expected<std::size_t> wait(dds_duration_t timeout);
  // Attaches the built-in readers to `waitset` (of the same participant) under `id`, so that one wait there
  // wakes on discovery news as well as on the caller's own readers and wake(); poll() then takes the news
  // (until it does, the waitset stays triggered).
  [[nodiscard]] Status attach(usvt::dds::WaitSet& waitset, dds_attach_t id) const;
  // Polls until `window` has passed (discovery of an already running system takes a few hundred ms).
  [[nodiscard]] Status collect(dds_duration_t window);
  // Waits until an endpoint of `topic` with type information is known; kTimeout naming topic and domain.
  // Prefers writers (their QoS tells how to read): once only readers are known, waits at most `writer_grace`
  // longer for a writer, then returns a reader.
  [[nodiscard]] Expected<EndpointInfo> wait_for_topic(const std::string& topic, dds_duration_t timeout,
                                                      dds_duration_t writer_grace = DDS_MSECS(500));

  [[nodiscard]] const std::map<std::string, ParticipantInfo>& participants() const { return participants_; }
  [[nodiscard]] const std::map<std::string, EndpointInfo>& endpoints() const { return endpoints_; }
  [[nodiscard]] std::vector<TopicInfo> topics() const;
  [[nodiscard]] std::vector<EndpointInfo> endpoints_of(const std::string& topic) const;
  [[nodiscard]] const std::string& own_participant_guid() const { return own_guid_; }
  [[nodiscard]] dds_domainid_t domain_id() const { return domain_id_; }

 private:
  Discovery() = default;
  Expected<std::size_t> poll_participants();
  Expected<std::size_t> poll_endpoints(dds_entity_t reader, bool writers);

  dds_entity_t participant_ = 0;
  dds_domainid_t domain_id_ = 0;
  std::string own_guid_;
  usvt::dds::Entity participant_reader_;
  usvt::dds::Entity publication_reader_;
  usvt::dds::Entity subscription_reader_;
  usvt::dds::Entity waitset_;
  std::map<std::string, ParticipantInfo> participants_;
  std::map<std::string, EndpointInfo> endpoints_;
  std::map<dds_instance_handle_t, std::string> instance_guids_;
};

// GUID as 4 groups of 8 hex digits.
[[nodiscard]] std::string guid_to_string(const dds_guid_t& guid);

}  // namespace usvt::bus
