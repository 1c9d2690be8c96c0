#include "usvt/bus/reader.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "usvt/dds/user_data.hpp"

namespace usvt::bus {
namespace {

constexpr std::size_t kTakeBatch = 64;

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};

// `timeout`, cut to what is left until `deadline` (never negative).
dds_duration_t bounded(dds_duration_t timeout, dds_time_t deadline) {
  if (deadline == DDS_NEVER) return timeout;
  const dds_time_t now = dds_time();
  return now >= deadline ? 0 : std::min<dds_duration_t>(timeout, deadline - now);
}

}  // namespace

Expected<usvt::dds::Entity> make_topic(
    dds_entity_t participant, const EndpointInfo& endpoint, dds_time_t deadline,
    const std::function<const dds_topic_descriptor_t*(const std::string& type_name)>& compiled_type) {
  if (!endpoint.type_info)
    return error(StatusCode::kUnsupported,
                 "topic '" + endpoint.topic + "': its endpoints announce no XTypes type information");
  dds_domainid_t domain = 0;
  (void)dds_get_domainid(participant, &domain);
  const std::string where = "topic '" + endpoint.topic + "' on domain " + std::to_string(domain);
  // dds_find_topic clones the remote topic (name, type and topic QoS), but only with topic discovery, which a
  // secure bus has off: there it would wait out its whole timeout. So: a remote topic already known, else a
  // topic from the announced type information, else the compiled type, and only then a wait for the remote
  // topic (types Cyclone cannot build a topic from).
  const auto find_remote_topic = [&](dds_duration_t timeout) {
    return dds_find_topic(DDS_FIND_SCOPE_GLOBAL, participant, endpoint.topic.c_str(),
                          endpoint.type_info.get(), timeout);
  };
  dds_entity_t topic = find_remote_topic(0);
  if (topic <= 0) {
    dds_topic_descriptor_t* descriptor = nullptr;
    const dds_return_t rc =
        dds_create_topic_descriptor(DDS_FIND_SCOPE_GLOBAL, participant, endpoint.type_info.get(),
                                    bounded(DDS_INFINITY, deadline), &descriptor);
    if (rc == DDS_RETCODE_OK) {
      topic = dds_create_topic(participant, descriptor, endpoint.topic.c_str(), nullptr, nullptr);
      (void)dds_delete_topic_descriptor(descriptor);
    } else {
      topic = rc;
    }
  }
  if (topic <= 0 && compiled_type) {
    if (const dds_topic_descriptor_t* compiled = compiled_type(endpoint.type_name))
      topic = dds_create_topic(participant, compiled, endpoint.topic.c_str(), nullptr, nullptr);
  }
  if (topic <= 0) topic = find_remote_topic(bounded(DDS_INFINITY, deadline));
  if (topic <= 0)
    return usvt::dds::dds_error(topic == 0 ? DDS_RETCODE_TIMEOUT : topic, "topic for the type of " + where);
  return usvt::dds::Entity(topic);
}

Expected<RawReader> RawReader::create(dds_entity_t participant, const std::string& topic,
                                      const RawReaderOptions& options) {
  auto discovery = Discovery::create(participant);
  if (!discovery) return discovery.status();
  auto endpoint = discovery->wait_for_topic(topic, bounded(options.discovery_timeout, options.deadline));
  if (!endpoint) return endpoint.status();
  return create(participant, *endpoint, discovery->endpoints_of(topic), options);
}

Expected<RawReader> RawReader::create(dds_entity_t participant, const EndpointInfo& endpoint,
                                      const std::vector<EndpointInfo>& all_endpoints,
                                      const RawReaderOptions& options) {
  if (!endpoint.type_info)
    return error(StatusCode::kUnsupported,
                 "topic '" + endpoint.topic + "': its endpoints announce no XTypes type information");
  RawReader reader;
  reader.topic_name_ = endpoint.topic;
  reader.type_name_ = endpoint.type_name;

  dds_domainid_t domain = 0;
  (void)dds_get_domainid(participant, &domain);
  const std::string where = "topic '" + endpoint.topic + "' on domain " + std::to_string(domain);

  // One budget for all the steps below (type_timeout, cut at the deadline).
  const dds_time_t type_deadline =
      std::min(options.deadline, dds_time() + bounded(options.type_timeout, options.deadline));
  auto topic = make_topic(participant, endpoint, type_deadline, options.compiled_type);
  if (!topic) return topic.status();
  reader.topic_ = std::move(*topic);

  auto type = resolve_type(participant, endpoint.type_info.get(), bounded(DDS_INFINITY, type_deadline));
  if (!type) return error(type.status().code(), where + ": " + type.status().message());
  reader.type_ = *type;

  // Match what the writers offer unless told otherwise.
  bool any_writer = false;
  bool all_reliable = true;
  bool all_durable = true;
  for (const EndpointInfo& other : all_endpoints) {
    if (!other.is_writer) continue;
    any_writer = true;
    ++reader.known_writers_;
    all_reliable = all_reliable && other.qos.reliability == Reliability::kReliable;
    all_durable = all_durable && other.qos.durability != Durability::kVolatile;
  }
  QosSummary& qos = reader.qos_;
  qos.reliability = options.reliability.value_or(any_writer && all_reliable ? Reliability::kReliable
                                                                            : Reliability::kBestEffort);
  qos.durability = options.durability.value_or(any_writer && all_durable ? Durability::kTransientLocal
                                                                         : Durability::kVolatile);
  qos.history = options.keep_all ? HistoryKind::kKeepAll : HistoryKind::kKeepLast;
  qos.depth = options.depth;

  std::unique_ptr<dds_qos_t, QosDeleter> dds_qos(dds_create_qos());
  dds_qset_reliability(
      dds_qos.get(),
      qos.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
      DDS_MSECS(100));
  dds_qset_durability(dds_qos.get(), qos.durability == Durability::kVolatile
                                         ? DDS_DURABILITY_VOLATILE
                                         : DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(dds_qos.get(), options.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                   options.depth);
  if (options.observer)
    dds_qset_userdata(dds_qos.get(), usvt::dds::kObserverUserData, std::strlen(usvt::dds::kObserverUserData));

  reader.reader_ =
      usvt::dds::Entity(dds_create_reader(participant, reader.topic_.handle(), dds_qos.get(), nullptr));
  if (!reader.reader_.valid()) return usvt::dds::dds_error(reader.reader_.handle(), "reader of " + where);
  reader.waitset_ = usvt::dds::Entity(dds_create_waitset(participant));
  if (!reader.waitset_.valid()) return usvt::dds::dds_error(reader.waitset_.handle(), "dds_create_waitset");
  reader.read_condition_ = dds_create_readcondition(reader.reader_.handle(), DDS_ANY_STATE);
  if (reader.read_condition_ < 0)
    return usvt::dds::dds_error(reader.read_condition_, "dds_create_readcondition");
  reader.guard_ = usvt::dds::Entity(dds_create_guardcondition(participant));
  if (!reader.guard_.valid())
    return usvt::dds::dds_error(reader.guard_.handle(), "dds_create_guardcondition");
  dds_return_t rc = dds_waitset_attach(reader.waitset_.handle(), reader.read_condition_, 0);
  if (rc == DDS_RETCODE_OK) rc = dds_waitset_attach(reader.waitset_.handle(), reader.guard_.handle(), 1);
  if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "dds_waitset_attach");
  return reader;
}

Expected<bool> RawReader::wait(dds_duration_t timeout) {
  std::array<dds_attach_t, 2> triggered{};
  const dds_return_t rc = dds_waitset_wait(waitset_.handle(), triggered.data(), triggered.size(), timeout);
  if (rc < 0) return usvt::dds::dds_error(rc, "dds_waitset_wait on " + topic_name_);
  bool guard = false;
  (void)dds_take_guardcondition(guard_.handle(), &guard);
  if (guard) return error(StatusCode::kCancelled, "reader of " + topic_name_ + " interrupted");
  return rc > 0;
}

void RawReader::interrupt() const {
  (void)dds_set_guardcondition(guard_.handle(), true);
}

Expected<std::size_t> RawReader::take(std::vector<RawSample>& out, std::size_t max) {
  std::size_t total = 0;
  while (total < max) {
    std::array<ddsi_serdata*, kTakeBatch> serdata{};
    std::array<dds_sample_info_t, kTakeBatch> infos{};
    const auto want = static_cast<std::uint32_t>(std::min(kTakeBatch, max - total));
    const dds_return_t n = dds_takecdr(reader_.handle(), serdata.data(), want, infos.data(), 0);
    if (n < 0) return usvt::dds::dds_error(n, "dds_takecdr on " + topic_name_);
    const dds_time_t now = dds_time();
    for (dds_return_t i = 0; i < n; ++i) {
      const auto index = static_cast<std::size_t>(i);
      RawSample sample;
      const std::uint32_t size = ddsi_serdata_size(serdata[index]);
      sample.bytes.resize(size);
      if (size > 0) ddsi_serdata_to_ser(serdata[index], 0, size, sample.bytes.data());
      sample.source_timestamp_ns = infos[index].source_timestamp;
      sample.reception_ns = now;
      sample.valid_data = infos[index].valid_data;
      sample.publication_handle = infos[index].publication_handle;
      ddsi_serdata_unref(serdata[index]);
      out.push_back(std::move(sample));
    }
    total += static_cast<std::size_t>(n);
    if (static_cast<std::uint32_t>(n) < want) break;
  }
  return total;
}

Expected<std::uint32_t> RawReader::wait_for_writers(std::uint32_t count, dds_time_t deadline) const {
  usvt::dds::Entity waitset(dds_create_waitset(dds_get_participant(reader_.handle())));
  if (!waitset.valid()) return usvt::dds::dds_error(waitset.handle(), "dds_create_waitset");
  dds_return_t rc = dds_set_status_mask(reader_.handle(), DDS_SUBSCRIPTION_MATCHED_STATUS);
  if (rc == DDS_RETCODE_OK) rc = dds_waitset_attach(waitset.handle(), reader_.handle(), 0);
  if (rc == DDS_RETCODE_OK) rc = dds_waitset_attach(waitset.handle(), guard_.handle(), 1);
  if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "waiting for the writers of " + topic_name_);
  while (true) {
    auto matched = matched_writers();  // also resets the status, so the next wait waits for a change
    if (!matched || *matched >= count || dds_time() >= deadline) return matched;
    rc = dds_waitset_wait_until(waitset.handle(), nullptr, 0, deadline);
    if (rc < 0) return usvt::dds::dds_error(rc, "dds_waitset_wait on the writers of " + topic_name_);
    bool guard = false;
    (void)dds_read_guardcondition(guard_.handle(), &guard);
    if (guard) return error(StatusCode::kCancelled, "reader of " + topic_name_ + " interrupted");
  }
}

Expected<std::uint32_t> RawReader::matched_writers() const {
  dds_subscription_matched_status_t status{};
  const dds_return_t rc = dds_get_subscription_matched_status(reader_.handle(), &status);
  if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "matched status of " + topic_name_);
  return status.current_count;
}

}  // namespace usvt::bus
