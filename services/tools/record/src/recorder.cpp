#include "usvt/record/recorder.hpp"
#include "usvt/record/topic_filter.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <regex>
#include <set>

#include "usvt/bus/types.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/record/compiled_types.hpp"
#include "usvt/record/schemas.hpp"

namespace usvt::record {

namespace {

constexpr std::uint32_t kTakeBatch = 64;

struct TopicReader {
  dds::Entity topic;
  dds::Entity reader;
  std::uint16_t channel = 0;
  RecordedTopic stats;
};

std::string iso_time(std::int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

bool is_builtin(const std::string& topic) {
  return topic.rfind("DCPS", 0) == 0;
}

}  // namespace

Expected<RecorderStats> record(const RecorderOptions& options, const std::atomic<bool>& stop) {
  if (!options.all && options.topics.empty() && options.regex.empty()) {
    return error(StatusCode::kInvalidArgument, "choose topics: --all, --topics a,b or --regex RE");
  }
  const auto filter = TopicFilter::create(options.all, options.topics, options.regex);
  if (!filter) return filter.status();
  auto selected = [&](const std::string& topic) { return !is_builtin(topic) && filter->matches(topic); };

  auto participant = dds::Participant::create({options.domain, options.dds_config});
  if (!participant) return participant.status();
  const dds_entity_t pp = participant->handle();
  dds::Entity publications(dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr));
  if (!publications.valid()) return dds::dds_error(publications.handle(), "create DCPSPublication reader");
  dds::Entity waitset(dds_create_waitset(pp));
  if (!waitset.valid()) return dds::dds_error(waitset.handle(), "create waitset");
  // Wakes on new announcements only; every wake re-reads all of them so failed topics are retried.
  const dds_entity_t pub_cond = dds_create_readcondition(
      publications.handle(), DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE);
  if (pub_cond < 0) return dds::dds_error(pub_cond, "create read condition");
  dds_return_t rc = dds_waitset_attach(waitset.handle(), pub_cond, 0);
  if (rc != DDS_RETCODE_OK) return dds::dds_error(rc, "attach read condition");

  auto writer = mcap::Writer::open(options.output, options.writer);
  if (!writer) return writer.status();
  const std::int64_t start_ns = dds_time();
  mcap::Metadata meta;
  meta.name = "usvt.recording";
  meta.entries = {{"host", host_name()},
                  {"start_time", iso_time(start_ns)},
                  {"start_time_ns", std::to_string(start_ns)},
                  {"usvt_version", USVT_RECORD_VERSION},
                  {"domain", std::to_string(participant->domain_id())},
                  {"command", options.command_line}};
  USVT_RETURN_IF_ERROR(writer->add_metadata(meta));

  std::map<std::string, std::unique_ptr<TopicReader>> readers;
  std::map<std::string, std::uint16_t> schema_ids;
  std::set<std::string> failed_topics;
  std::map<std::string, int> attempts;
  constexpr int kMaxAttempts = 3;
  std::vector<std::uint8_t> buffer;
  auto& log = log::get();

  auto add_topic = [&](const dds_builtintopic_endpoint_t& ep) -> Status {
    const std::string name = ep.topic_name;
    const std::string type_name = ep.type_name;
    const dds_typeinfo_t* type_info = nullptr;
    if (dds_builtintopic_get_endpoint_type_info(const_cast<dds_builtintopic_endpoint_t*>(&ep), &type_info) !=
            DDS_RETCODE_OK ||
        type_info == nullptr) {
      failed_topics.insert(name);
      return error(StatusCode::kNotFound, "topic '" + name + "' (" + type_name +
                                              "): the writer announced no type information; not recorded");
    }
    auto tr = std::make_unique<TopicReader>();
    tr->topic =
        dds::Entity(dds_find_topic(DDS_FIND_SCOPE_GLOBAL, pp, name.c_str(), type_info, options.type_timeout));
    if (!tr->topic.valid()) {
      // Cyclone 0.10 cannot build some types from type objects (e.g. keyed ones): use the compiled usvt
      // type of that name if there is one; otherwise the caller retries.
      const dds_return_t find_rc = tr->topic.handle() == 0 ? DDS_RETCODE_TIMEOUT : tr->topic.handle();
      tr->topic.release();
      const dds_topic_descriptor_t* desc = compiled_usvt_type(type_name);
      if (desc == nullptr) return dds::dds_error(find_rc, "find topic '" + name + "' of type " + type_name);
      tr->topic = dds::Entity(dds_create_topic(pp, desc, name.c_str(), nullptr, nullptr));
      if (!tr->topic.valid()) return dds::dds_error(tr->topic.handle(), "create topic '" + name + "'");
      log.info("topic '{}': type {} taken from the compiled usvt types ({})", name, type_name,
               dds_strretcode(find_rc));
    }
    dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
    dds_duration_t blocking = 0;
    dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
    if (ep.qos != nullptr) {
      (void)dds_qget_reliability(ep.qos, &reliability, &blocking);
      (void)dds_qget_durability(ep.qos, &durability);
    }
    const bool latched = durability != DDS_DURABILITY_VOLATILE;
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, reliability, DDS_MSECS(100));
    dds_qset_durability(qos, latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, options.queue_depth);
    tr->reader = dds::Entity(dds_create_reader(pp, tr->topic.handle(), qos, nullptr));
    dds_delete_qos(qos);
    if (!tr->reader.valid()) return dds::dds_error(tr->reader.handle(), "create reader on '" + name + "'");
    const dds_entity_t cond = dds_create_readcondition(tr->reader.handle(), DDS_ANY_STATE);
    if (cond < 0) return dds::dds_error(cond, "read condition on '" + name + "'");
    rc = dds_waitset_attach(waitset.handle(), cond, 0);
    if (rc != DDS_RETCODE_OK) return dds::dds_error(rc, "attach '" + name + "'");

    std::uint16_t schema_id = 0;
    const auto known = schema_ids.find(type_name);
    if (known != schema_ids.end()) {
      schema_id = known->second;
    } else if (const auto text = usvt_idl_schema(type_name)) {
      const auto id = writer->add_schema({0, type_name, "omgidl", *text});
      if (!id) return id.status();
      schema_id = *id;
      schema_ids[type_name] = schema_id;
    } else {
      // Not a usvt type: IDL text from the discovered type objects (usvt::bus).
      const auto type = bus::resolve_local_type(tr->topic.handle(), options.type_timeout);
      if (type) {
        const auto id = writer->add_schema({0, type_name, "omgidl", bus::idl_text(**type)});
        if (!id) return id.status();
        schema_id = *id;
        schema_ids[type_name] = schema_id;
      } else {
        log.warn("topic '{}': no IDL text for type {} ({}); recorded without a schema", name, type_name,
                 type.status().to_string());
      }
    }
    mcap::Channel channel;
    channel.schema_id = schema_id;
    channel.topic = name;
    channel.message_encoding = "cdr";
    channel.metadata = {{"dds_type", type_name},
                        {"reliability", reliability == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort"},
                        {"durability", latched ? "transient_local" : "volatile"}};
    const auto ch = writer->add_channel(channel);
    if (!ch) return ch.status();
    tr->channel = *ch;
    tr->stats.topic = name;
    tr->stats.type_name = type_name;
    tr->stats.has_schema = schema_id != 0;
    log.info("recording '{}' ({}, {}{})", name, type_name, channel.metadata["reliability"],
             latched ? ", latched" : "");
    readers[name] = std::move(tr);
    return Status::ok();
  };

  auto poll_publications = [&]() -> Status {
    void* samples[kTakeBatch] = {};
    dds_sample_info_t infos[kTakeBatch];
    const dds_return_t n =
        dds_read_mask(publications.handle(), samples, infos, kTakeBatch, kTakeBatch, DDS_ANY_STATE);
    if (n < 0) return dds::dds_error(n, "read DCPSPublication");
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      const std::string name = ep->topic_name;
      if (!selected(name) || readers.count(name) != 0 || failed_topics.count(name) != 0) continue;
      const Status st = add_topic(*ep);
      if (!st.is_ok()) {
        log.warn("{}", st.to_string());
        if (++attempts[name] >= kMaxAttempts) {
          log.error("topic '{}' not recorded after {} attempts", name, kMaxAttempts);
          failed_topics.insert(name);
        }
      }
    }
    (void)dds_return_loan(publications.handle(), samples, n);
    return Status::ok();
  };

  auto drain = [&](TopicReader& tr) -> Status {
    ddsi_serdata* sds[kTakeBatch] = {};
    dds_sample_info_t infos[kTakeBatch];
    for (;;) {
      const dds_return_t n = dds_takecdr(tr.reader.handle(), sds, kTakeBatch, infos, DDS_ANY_STATE);
      if (n < 0) return dds::dds_error(n, "take from '" + tr.stats.topic + "'");
      const auto log_time = static_cast<std::uint64_t>(dds_time());
      Status st;
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data && st.is_ok()) {
          const std::uint32_t size = ddsi_serdata_size(sds[i]);
          buffer.resize(size);
          ddsi_serdata_to_ser(sds[i], 0, size, buffer.data());
          st = writer->write(tr.channel, log_time, static_cast<std::uint64_t>(infos[i].source_timestamp),
                             buffer.data(), buffer.size(), static_cast<std::uint32_t>(tr.stats.messages));
          ++tr.stats.messages;
          tr.stats.bytes += size;
        }
        ddsi_serdata_unref(sds[i]);
      }
      USVT_RETURN_IF_ERROR(st);
      if (n < static_cast<dds_return_t>(kTakeBatch)) return Status::ok();
    }
  };

  while (!stop.load(std::memory_order_acquire)) {
    rc = dds_waitset_wait(waitset.handle(), nullptr, 0, DDS_MSECS(100));
    if (rc < 0) return dds::dds_error(rc, "waitset wait");
    USVT_RETURN_IF_ERROR(poll_publications());
    for (auto& [name, tr] : readers)
      USVT_RETURN_IF_ERROR(drain(*tr));
    USVT_RETURN_IF_ERROR(writer->poll(std::chrono::steady_clock::now()));
  }
  for (auto& [name, tr] : readers)
    USVT_RETURN_IF_ERROR(drain(*tr));

  RecorderStats stats;
  for (auto& [name, tr] : readers) {
    dds_sample_lost_status_t lost{};
    if (dds_get_sample_lost_status(tr->reader.handle(), &lost) == DDS_RETCODE_OK) {
      tr->stats.lost = lost.total_count;
    }
    stats.messages += tr->stats.messages;
    stats.bytes += tr->stats.bytes;
    stats.topics.push_back(tr->stats);
  }
  USVT_RETURN_IF_ERROR(writer->close());
  stats.chunks = writer->counters().chunks;
  stats.files = writer->files();
  stats.duration_s = static_cast<double>(dds_time() - start_ns) * 1e-9;
  return stats;
}

}  // namespace usvt::record
