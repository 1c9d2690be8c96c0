#include "usvt/bus/discovery.hpp"

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>

namespace usvt::bus {
namespace {

constexpr std::size_t kTakeBatch = 32;

std::string property(const dds_qos_t* qos, const char* name) {
  char* value = nullptr;
  if (qos == nullptr || !dds_qget_prop(qos, name, &value) || value == nullptr) return {};
  std::string text(value);
  dds_free(value);
  return text;
}

QosSummary summarize(const dds_qos_t* qos) {
  QosSummary summary;
  if (qos == nullptr) return summary;
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
  dds_duration_t max_blocking = 0;
  if (dds_qget_reliability(qos, &reliability, &max_blocking))
    summary.reliability =
        reliability == DDS_RELIABILITY_RELIABLE ? Reliability::kReliable : Reliability::kBestEffort;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  if (dds_qget_durability(qos, &durability)) {
    switch (durability) {
      case DDS_DURABILITY_VOLATILE:
        summary.durability = Durability::kVolatile;
        break;
      case DDS_DURABILITY_TRANSIENT_LOCAL:
        summary.durability = Durability::kTransientLocal;
        break;
      case DDS_DURABILITY_TRANSIENT:
        summary.durability = Durability::kTransient;
        break;
      case DDS_DURABILITY_PERSISTENT:
        summary.durability = Durability::kPersistent;
        break;
    }
  }
  dds_history_kind_t history = DDS_HISTORY_KEEP_LAST;
  std::int32_t depth = 1;
  if (dds_qget_history(qos, &history, &depth)) {
    summary.history = history == DDS_HISTORY_KEEP_ALL ? HistoryKind::kKeepAll : HistoryKind::kKeepLast;
    summary.depth = depth;
  }
  return summary;
}

bool same_qos(const QosSummary& a, const QosSummary& b) {
  return a.reliability == b.reliability && a.durability == b.durability && a.history == b.history &&
         (a.history == HistoryKind::kKeepAll || a.depth == b.depth);
}

void add_distinct(std::vector<QosSummary>& list, const QosSummary& qos) {
  for (const QosSummary& known : list)
    if (same_qos(known, qos)) return;
  list.push_back(qos);
}

std::shared_ptr<const dds_typeinfo_t> owned(dds_typeinfo_t* type_info) {
  return std::shared_ptr<const dds_typeinfo_t>(
      type_info, [](const dds_typeinfo_t* p) { (void)dds_free_typeinfo(const_cast<dds_typeinfo_t*>(p)); });
}

// The type information points into the sample's QoS, which goes back with the loan: keep a copy of the QoS.
std::shared_ptr<const dds_typeinfo_t> announced_type_info(dds_builtintopic_endpoint_t* sample) {
  const dds_typeinfo_t* type_info = nullptr;
  if (sample->qos == nullptr ||
      dds_builtintopic_get_endpoint_type_info(sample, &type_info) != DDS_RETCODE_OK || type_info == nullptr)
    return nullptr;
  std::shared_ptr<dds_qos_t> copy(dds_create_qos(), [](dds_qos_t* qos) { dds_delete_qos(qos); });
  if (dds_copy_qos(copy.get(), sample->qos) != DDS_RETCODE_OK) return nullptr;
  dds_builtintopic_endpoint_t view = *sample;
  view.qos = copy.get();
  if (dds_builtintopic_get_endpoint_type_info(&view, &type_info) != DDS_RETCODE_OK || type_info == nullptr)
    return nullptr;
  return std::shared_ptr<const dds_typeinfo_t>(copy, type_info);  // shares ownership of the QoS copy
}

// Endpoints of this process carry no type information in their built-in samples; the local topic has it.
std::shared_ptr<const dds_typeinfo_t> local_type_info(dds_entity_t participant,
                                                      const std::string& topic_name) {
  const dds_entity_t topic =
      dds_find_topic(DDS_FIND_SCOPE_LOCAL_DOMAIN, participant, topic_name.c_str(), nullptr, 0);
  if (topic <= 0) return nullptr;
  dds_typeinfo_t* type_info = nullptr;
  const dds_return_t rc = dds_get_typeinfo(topic, &type_info);
  (void)dds_delete(topic);
  return rc == DDS_RETCODE_OK ? owned(type_info) : nullptr;
}

}  // namespace

std::string guid_to_string(const dds_guid_t& guid) {
  std::string text;
  char group[9];
  for (std::size_t g = 0; g < 4; ++g) {
    std::snprintf(group, sizeof(group), "%02x%02x%02x%02x", guid.v[4 * g], guid.v[4 * g + 1],
                  guid.v[4 * g + 2], guid.v[4 * g + 3]);
    if (g > 0) text += ':';
    text += group;
  }
  return text;
}

const char* to_string(Reliability reliability) {
  return reliability == Reliability::kReliable ? "reliable" : "best-effort";
}

const char* to_string(Durability durability) {
  switch (durability) {
    case Durability::kVolatile:
      return "volatile";
    case Durability::kTransientLocal:
      return "transient-local";
    case Durability::kTransient:
      return "transient";
    case Durability::kPersistent:
      return "persistent";
  }
  return "?";
}

std::string to_string(const QosSummary& qos) {
  std::string text = std::string(to_string(qos.reliability)) + " " + to_string(qos.durability) + " ";
  text += qos.history == HistoryKind::kKeepAll ? std::string("keep-all")
                                               : "keep-last(" + std::to_string(qos.depth) + ")";
  return text;
}

Expected<Discovery> Discovery::create(dds_entity_t participant) {
  Discovery discovery;
  discovery.participant_ = participant;
  dds_guid_t guid;
  dds_return_t rc = dds_get_guid(participant, &guid);
  if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "dds_get_guid of the participant");
  discovery.own_guid_ = guid_to_string(guid);
  rc = dds_get_domainid(participant, &discovery.domain_id_);
  if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "dds_get_domainid");

  const struct {
    dds_entity_t topic;
    usvt::dds::Entity* reader;
    const char* name;
  } builtins[] = {{DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, &discovery.participant_reader_, "DCPSParticipant"},
                  {DDS_BUILTIN_TOPIC_DCPSPUBLICATION, &discovery.publication_reader_, "DCPSPublication"},
                  {DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, &discovery.subscription_reader_, "DCPSSubscription"}};
  discovery.waitset_ = usvt::dds::Entity(dds_create_waitset(participant));
  if (!discovery.waitset_.valid())
    return usvt::dds::dds_error(discovery.waitset_.handle(), "dds_create_waitset");
  for (const auto& builtin : builtins) {
    *builtin.reader = usvt::dds::Entity(dds_create_reader(participant, builtin.topic, nullptr, nullptr));
    if (!builtin.reader->valid())
      return usvt::dds::dds_error(builtin.reader->handle(), std::string("reader of ") + builtin.name);
    const dds_entity_t condition = dds_create_readcondition(builtin.reader->handle(), DDS_ANY_STATE);
    if (condition < 0)
      return usvt::dds::dds_error(condition, std::string("read condition of ") + builtin.name);
    rc = dds_waitset_attach(discovery.waitset_.handle(), condition, builtin.reader->handle());
    if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "dds_waitset_attach");
  }
  return discovery;
}

Expected<std::size_t> Discovery::poll_participants() {
  std::size_t changes = 0;
  while (true) {
    std::array<void*, kTakeBatch> samples{};
    std::array<dds_sample_info_t, kTakeBatch> infos{};
    const dds_return_t n =
        dds_take(participant_reader_.handle(), samples.data(), infos.data(), kTakeBatch, kTakeBatch);
    if (n < 0) return usvt::dds::dds_error(n, "take DCPSParticipant");
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* sample =
          static_cast<const dds_builtintopic_participant_t*>(samples[static_cast<std::size_t>(i)]);
      const dds_sample_info_t& info = infos[static_cast<std::size_t>(i)];
      if (info.valid_data && info.instance_state == DDS_IST_ALIVE) {
        ParticipantInfo participant;
        participant.guid = guid_to_string(sample->key);
        if (participant.guid == own_guid_) continue;
        participant.host = property(sample->qos, "__Hostname");
        participant.process_name = property(sample->qos, "__ProcessName");
        const std::string pid = property(sample->qos, "__Pid");
        if (!pid.empty()) participant.pid = std::strtoll(pid.c_str(), nullptr, 10);
        instance_guids_[info.instance_handle] = participant.guid;
        participants_[participant.guid] = participant;
        ++changes;
      } else if (info.instance_state != DDS_IST_ALIVE) {
        if (auto found = instance_guids_.find(info.instance_handle); found != instance_guids_.end()) {
          changes += participants_.erase(found->second);
          instance_guids_.erase(found);
        }
      }
    }
    if (n > 0) (void)dds_return_loan(participant_reader_.handle(), samples.data(), n);
    if (static_cast<std::size_t>(n) < kTakeBatch) return changes;
  }
}

Expected<std::size_t> Discovery::poll_endpoints(dds_entity_t reader, bool writers) {
  std::size_t changes = 0;
  while (true) {
    std::array<void*, kTakeBatch> samples{};
    std::array<dds_sample_info_t, kTakeBatch> infos{};
    const dds_return_t n = dds_take(reader, samples.data(), infos.data(), kTakeBatch, kTakeBatch);
    if (n < 0) return usvt::dds::dds_error(n, writers ? "take DCPSPublication" : "take DCPSSubscription");
    for (dds_return_t i = 0; i < n; ++i) {
      auto* sample = static_cast<dds_builtintopic_endpoint_t*>(samples[static_cast<std::size_t>(i)]);
      const dds_sample_info_t& info = infos[static_cast<std::size_t>(i)];
      if (info.valid_data && info.instance_state == DDS_IST_ALIVE) {
        EndpointInfo endpoint;
        endpoint.guid = guid_to_string(sample->key);
        endpoint.participant_guid = guid_to_string(sample->participant_key);
        if (endpoint.participant_guid == own_guid_) continue;
        endpoint.topic = sample->topic_name != nullptr ? sample->topic_name : "";
        endpoint.type_name = sample->type_name != nullptr ? sample->type_name : "";
        endpoint.is_writer = writers;
        endpoint.qos = summarize(sample->qos);
        endpoint.type_info = announced_type_info(sample);
        if (!endpoint.type_info) endpoint.type_info = local_type_info(participant_, endpoint.topic);
        instance_guids_[info.instance_handle] = endpoint.guid;
        endpoints_[endpoint.guid] = std::move(endpoint);
        ++changes;
      } else if (info.instance_state != DDS_IST_ALIVE) {
        if (auto found = instance_guids_.find(info.instance_handle); found != instance_guids_.end()) {
          changes += endpoints_.erase(found->second);
          instance_guids_.erase(found);
        }
      }
    }
    if (n > 0) (void)dds_return_loan(reader, samples.data(), n);
    if (static_cast<std::size_t>(n) < kTakeBatch) return changes;
  }
}

Expected<std::size_t> Discovery::poll() {
  auto participants = poll_participants();
  if (!participants) return participants.status();
  auto publications = poll_endpoints(publication_reader_.handle(), true);
  if (!publications) return publications.status();
  auto subscriptions = poll_endpoints(subscription_reader_.handle(), false);
  if (!subscriptions) return subscriptions.status();
  return *participants + *publications + *subscriptions;
}

Expected<std::size_t> Discovery::wait(dds_duration_t timeout) {
  std::array<dds_attach_t, 3> triggered{};
  const dds_return_t rc = dds_waitset_wait(waitset_.handle(), triggered.data(), triggered.size(), timeout);
  if (rc < 0) return usvt::dds::dds_error(rc, "dds_waitset_wait on the built-in topics");
  return poll();
}

Status Discovery::attach(usvt::dds::WaitSet& waitset, dds_attach_t id) const {
  for (const usvt::dds::Entity* reader : {&participant_reader_, &publication_reader_, &subscription_reader_})
    USVT_RETURN_IF_ERROR(waitset.attach_reader(reader->handle(), id));
  return Status::ok();
}

Status Discovery::collect(dds_duration_t window) {
  const dds_time_t deadline = dds_time() + window;
  while (true) {
    const dds_time_t now = dds_time();
    if (now >= deadline) return Status::ok();
    auto changes = wait(deadline - now);
    if (!changes) return changes.status();
  }
}

std::vector<EndpointInfo> Discovery::endpoints_of(const std::string& topic) const {
  std::vector<EndpointInfo> found;
  for (const auto& entry : endpoints_)
    if (entry.second.topic == topic) found.push_back(entry.second);
  return found;
}

Expected<EndpointInfo> Discovery::wait_for_topic(const std::string& topic, dds_duration_t timeout,
                                                 dds_duration_t writer_grace) {
  dds_time_t deadline = dds_time() + timeout;
  bool reader_seen = false;
  auto initial = poll();
  if (!initial) return initial.status();
  while (true) {
    const EndpointInfo* best = nullptr;
    for (const auto& entry : endpoints_) {
      const EndpointInfo& endpoint = entry.second;
      if (endpoint.topic != topic || !endpoint.type_info) continue;
      if (best == nullptr || (endpoint.is_writer && !best->is_writer)) best = &endpoint;
    }
    if (best != nullptr && best->is_writer) return *best;
    const dds_time_t now = dds_time();
    if (best != nullptr && !reader_seen) {
      reader_seen = true;
      deadline = std::min(deadline, now + writer_grace);
    }
    if (now >= deadline) {
      if (best != nullptr) return *best;  // only readers: still enough to know the type
      return error(StatusCode::kTimeout, "topic '" + topic + "' not found on domain " +
                                             std::to_string(domain_id_) + " within " +
                                             std::to_string((timeout + 999999) / 1000000) + " ms");
    }
    auto changes = wait(deadline - now);
    if (!changes) return changes.status();
  }
}

std::vector<TopicInfo> Discovery::topics() const {
  std::map<std::string, TopicInfo> by_name;
  for (const auto& entry : endpoints_) {
    const EndpointInfo& endpoint = entry.second;
    if (endpoint.topic.rfind("DCPS", 0) == 0) continue;  // built-in topics
    TopicInfo& topic = by_name[endpoint.topic];
    topic.name = endpoint.topic;
    if (std::find(topic.type_names.begin(), topic.type_names.end(), endpoint.type_name) ==
        topic.type_names.end())
      topic.type_names.push_back(endpoint.type_name);
    if (endpoint.is_writer) {
      ++topic.writers;
      add_distinct(topic.writer_qos, endpoint.qos);
    } else {
      ++topic.readers;
      add_distinct(topic.reader_qos, endpoint.qos);
    }
  }
  std::vector<TopicInfo> topics;
  for (auto& entry : by_name)
    topics.push_back(std::move(entry.second));
  return topics;
}

}  // namespace usvt::bus
