#include "usvt/record/recorder.hpp"
#include "usvt/record/topic_filter.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <regex>
#include <set>

#include "foxglove_channels.hpp"
#include "usvt/bus/cdr.hpp"
#include "usvt/bus/discovery.hpp"
#include "usvt/bus/reader.hpp"
#include "usvt/bus/types.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/foxglove/convert.hpp"
#include "usvt/record/compiled_types.hpp"
#include "usvt/record/schemas.hpp"
#include "usvt/record/xcdr.hpp"

namespace usvt::record {

namespace {

constexpr std::size_t kTakeBatch = 64;
constexpr int kMaxAttempts = 3;
constexpr dds_attach_t kDiscoveryId = 0;

struct TopicReader {
  bus::RawReader reader;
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

mcap::Metadata recording_metadata(const RecorderOptions& options, dds_domainid_t domain,
                                  std::int64_t start_ns) {
  mcap::Metadata meta;
  meta.name = "usvt.recording";
  meta.entries = {{"host", host_name()},
                  {"start_time", iso_time(start_ns)},
                  {"start_time_ns", std::to_string(start_ns)},
                  {"usvt_version", USVT_RECORD_VERSION},
                  {"domain", std::to_string(domain)},
                  {"command", options.command_line}};
  return meta;
}

// The topics being recorded: a raw-CDR reader (usvt::bus) and an MCAP channel per topic, opened as their
// writers are discovered; a topic whose reader cannot be made is retried on later announcements, at most
// kMaxAttempts times.
class Session {
 public:
  Session(const RecorderOptions& options, dds_entity_t participant, dds::WaitSet& waitset,
          mcap::Writer& writer)
      : options_(options), participant_(participant), waitset_(waitset), writer_(writer), foxglove_(writer) {}

  // Opens a reader for every newly discovered writer of a selected topic.
  void open_new_topics(const bus::Discovery& discovery, const TopicFilter& filter);
  // Writes what every reader holds into the recording.
  [[nodiscard]] Status drain();
  [[nodiscard]] RecorderStats stats() const;

 private:
  [[nodiscard]] Status open_topic(const bus::EndpointInfo& writer, const bus::Discovery& discovery);
  [[nodiscard]] Expected<std::uint16_t> schema_for(const std::string& type_name,
                                                   const bus::RawReader& reader);
  [[nodiscard]] Status drain(TopicReader& topic);
  // The bytes to store for `sample` (options_.stored_cdr): its XCDR1 form in xcdr1_ when that converts back
  // to exactly the received bytes, else the received bytes.
  [[nodiscard]] const std::vector<std::uint8_t>& stored_bytes(const bus::RawSample& sample, TopicReader& tr);

  const RecorderOptions& options_;
  dds_entity_t participant_;
  dds::WaitSet& waitset_;
  mcap::Writer& writer_;
  std::map<std::string, std::unique_ptr<TopicReader>> readers_;
  std::map<std::string, std::uint16_t> schema_ids_;
  std::set<std::string> failed_topics_;
  std::map<std::string, int> attempts_;
  std::vector<bus::RawSample> samples_;
  std::vector<std::uint8_t> xcdr1_;
  FoxgloveChannels foxglove_;
};

void Session::open_new_topics(const bus::Discovery& discovery, const TopicFilter& filter) {
  auto& log = log::get();
  for (const auto& [guid, endpoint] : discovery.endpoints()) {
    const std::string& name = endpoint.topic;
    if (!endpoint.is_writer || is_builtin(name) || !filter.matches(name)) continue;
    if (readers_.count(name) != 0 || failed_topics_.count(name) != 0) continue;
    if (!endpoint.type_info) {
      failed_topics_.insert(name);
      log.warn("topic '{}' ({}): the writer announced no type information; not recorded", name,
               endpoint.type_name);
      continue;
    }
    const Status st = open_topic(endpoint, discovery);
    if (st.is_ok()) continue;
    log.warn("{}", st.to_string());
    if (++attempts_[name] >= kMaxAttempts) {
      log.error("topic '{}' not recorded after {} attempts", name, kMaxAttempts);
      failed_topics_.insert(name);
    }
  }
}

Status Session::open_topic(const bus::EndpointInfo& writer, const bus::Discovery& discovery) {
  const std::string& name = writer.topic;
  const std::string& type_name = writer.type_name;
  // Read as this writer offers: its reliability, latched (transient local) if it keeps data for late joiners.
  const bool latched = writer.qos.durability != bus::Durability::kVolatile;
  bus::RawReaderOptions ro;
  ro.reliability = writer.qos.reliability;
  ro.durability = latched ? bus::Durability::kTransientLocal : bus::Durability::kVolatile;
  ro.depth = options_.queue_depth;
  ro.type_timeout = options_.type_timeout;
  ro.observer = !options_.counted;
  // Cyclone 0.10 cannot build some types from type objects (e.g. keyed ones): the compiled usvt type then.
  ro.compiled_type = [](const std::string& type) { return compiled_usvt_type(type); };
  auto reader = bus::RawReader::create(participant_, writer, discovery.endpoints_of(name), ro);
  if (!reader) return reader.status();
  USVT_RETURN_IF_ERROR(
      waitset_.attach_reader(reader->reader(), static_cast<dds_attach_t>(readers_.size() + 1)));
  const auto schema_id = schema_for(type_name, *reader);
  if (!schema_id) return schema_id.status();

  const bool reliable = writer.qos.reliability == bus::Reliability::kReliable;
  mcap::Channel channel;
  channel.schema_id = *schema_id;
  channel.topic = name;
  channel.message_encoding = "cdr";
  channel.metadata = {{"dds_type", type_name},
                      {"reliability", reliable ? "reliable" : "best_effort"},
                      {"durability", latched ? "transient_local" : "volatile"},
                      {"stored_cdr", options_.stored_cdr == StoredCdr::kXcdr1 ? "xcdr1" : "wire"}};
  const auto ch = writer_.add_channel(channel);
  if (!ch) return ch.status();
  auto tr = std::make_unique<TopicReader>(TopicReader{std::move(*reader), *ch, {}});
  tr->stats.topic = name;
  tr->stats.type_name = type_name;
  tr->stats.has_schema = *schema_id != 0;
  log::get().info("recording '{}' ({}, {}{})", name, type_name, channel.metadata["reliability"],
                  latched ? ", latched" : "");
  readers_[name] = std::move(tr);
  return Status::ok();
}

// The usvt IDL for a usvt type, else IDL text from the discovered type objects (usvt::bus); 0: no schema.
Expected<std::uint16_t> Session::schema_for(const std::string& type_name, const bus::RawReader& reader) {
  const auto known = schema_ids_.find(type_name);
  if (known != schema_ids_.end()) return known->second;
  std::optional<std::string> text = usvt_idl_schema(type_name);
  if (!text && reader.type()) text = bus::idl_text(*reader.type());
  if (!text) {
    log::get().warn("topic '{}': no IDL text for type {}; recorded without a schema", reader.topic_name(),
                    type_name);
    return std::uint16_t{0};
  }
  const auto id = writer_.add_schema({0, type_name, "omgidl", *text});
  if (!id) return id.status();
  schema_ids_[type_name] = *id;
  return *id;
}

Status Session::drain() {
  for (auto& [name, tr] : readers_)
    USVT_RETURN_IF_ERROR(drain(*tr));
  return Status::ok();
}

Status Session::drain(TopicReader& tr) {
  for (;;) {
    samples_.clear();
    const auto n = tr.reader.take(samples_, kTakeBatch);
    if (!n) return n.status();
    for (const bus::RawSample& sample : samples_) {
      if (!sample.valid_data) continue;
      const std::vector<std::uint8_t>& bytes = stored_bytes(sample, tr);
      USVT_RETURN_IF_ERROR(writer_.write(tr.channel, static_cast<std::uint64_t>(sample.reception_ns),
                                         static_cast<std::uint64_t>(sample.source_timestamp_ns), bytes.data(),
                                         bytes.size(), static_cast<std::uint32_t>(tr.stats.messages)));
      ++tr.stats.messages;
      tr.stats.bytes += bytes.size();
      if (options_.foxglove && tr.reader.type() && foxglove::is_source(tr.stats.topic))
        USVT_RETURN_IF_ERROR(foxglove_.write(tr.stats.topic, *tr.reader.type(), sample.bytes,
                                             static_cast<std::uint64_t>(sample.reception_ns),
                                             static_cast<std::uint64_t>(sample.source_timestamp_ns)));
    }
    if (*n < kTakeBatch) return Status::ok();
  }
}

const std::vector<std::uint8_t>& Session::stored_bytes(const bus::RawSample& sample, TopicReader& tr) {
  if (options_.stored_cdr == StoredCdr::kWire) return sample.bytes;
  const auto version = cdr_version(sample.bytes.data(), sample.bytes.size());
  if (version && *version == CdrVersion::kXcdr1) return sample.bytes;  // already what every reader reads
  std::string why;
  if (!version) {
    why = version.status().to_string();
  } else if (!tr.reader.type()) {
    why = "no type tree for " + tr.stats.type_name;
  } else {
    const bus::Type& type = *tr.reader.type();
    auto xcdr1 = transcode_cdr(sample.bytes.data(), sample.bytes.size(), type, CdrVersion::kXcdr1);
    if (xcdr1) {
      const auto back = transcode_cdr(xcdr1->data(), xcdr1->size(), type, CdrVersion::kXcdr2);
      if (back && *back == sample.bytes) {
        xcdr1_ = std::move(*xcdr1);
        ++tr.stats.transcoded;
        return xcdr1_;
      }
      why = back ? "the XCDR1 form does not convert back to the received bytes" : back.status().to_string();
    } else {
      why = xcdr1.status().to_string();
    }
  }
  if (tr.stats.kept_wire++ == 0) {
    tr.stats.why_kept = why;
    log::get().warn("topic '{}': sample stored as received (XCDR2), not as XCDR1: {}", tr.stats.topic, why);
  }
  return sample.bytes;
}

RecorderStats Session::stats() const {
  RecorderStats stats;
  for (const auto& [name, tr] : readers_) {
    RecordedTopic topic = tr->stats;
    dds_sample_lost_status_t lost{};
    if (dds_get_sample_lost_status(tr->reader.reader(), &lost) == DDS_RETCODE_OK)
      topic.lost = lost.total_count;
    stats.messages += topic.messages;
    stats.bytes += topic.bytes;
    stats.topics.push_back(topic);
  }
  stats.foxglove_messages = foxglove_.messages();
  stats.foxglove_rejected = foxglove_.rejected();
  return stats;
}

}  // namespace

Expected<RecorderStats> record(const RecorderOptions& options, const std::atomic<bool>& stop) {
  if (!options.all && options.topics.empty() && options.regex.empty()) {
    return error(StatusCode::kInvalidArgument, "choose topics: --all, --topics a,b or --regex RE");
  }
  const auto filter = TopicFilter::create(options.all, options.topics, options.regex);
  if (!filter) return filter.status();

  auto participant = dds::Participant::create({options.domain, options.dds_config});
  if (!participant) return participant.status();
  // Topics and their writers through usvt::bus, as usvt-spy finds them; one waitset wakes on discovery news
  // and on data.
  auto discovery = bus::Discovery::create(participant->handle());
  if (!discovery) return discovery.status();
  auto waitset = dds::WaitSet::create(*participant);
  if (!waitset) return waitset.status();
  USVT_RETURN_IF_ERROR(discovery->attach(*waitset, kDiscoveryId));

  auto writer = mcap::Writer::open(options.output, options.writer);
  if (!writer) return writer.status();
  const std::int64_t start_ns = dds_time();
  USVT_RETURN_IF_ERROR(writer->add_metadata(recording_metadata(options, participant->domain_id(), start_ns)));

  Session session(options, participant->handle(), *waitset, *writer);
  while (!stop.load(std::memory_order_acquire)) {
    const auto woken = waitset->wait(std::chrono::milliseconds(100));
    if (!woken) return woken.status();
    const auto changes = discovery->poll();
    if (!changes) return changes.status();
    session.open_new_topics(*discovery, *filter);
    USVT_RETURN_IF_ERROR(session.drain());
    USVT_RETURN_IF_ERROR(writer->poll(std::chrono::steady_clock::now()));
  }
  USVT_RETURN_IF_ERROR(session.drain());

  RecorderStats stats = session.stats();
  USVT_RETURN_IF_ERROR(writer->close());
  stats.chunks = writer->counters().chunks;
  stats.files = writer->files();
  stats.duration_s = static_cast<double>(dds_time() - start_ns) * 1e-9;
  return stats;
}

}  // namespace usvt::record
