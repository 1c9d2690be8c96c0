#include "usvt/record/player.hpp"
#include "usvt/record/topic_filter.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <regex>
#include <set>

#include "usvt/bus/discovery.hpp"
#include "usvt/bus/reader.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/entry_time.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/mcap/reader.hpp"
#include "usvt/record/compiled_types.hpp"
#include "usvt/record/raw_cdr.hpp"
#include "usvt/record/xcdr.hpp"

namespace usvt::record {

namespace {

struct TopicWriter {
  dds::Entity topic;
  dds::Entity writer;
  PlayedTopic stats;
  CdrVersion writes = CdrVersion::kXcdr2;  // the writer's data representation
  bus::TypePtr type;                       // for re-encoding stored samples into it; null: none known
};

// The XCDR version a writer sends (its data representation QoS, which Cyclone fills in at creation).
CdrVersion writer_cdr_version(dds_entity_t writer) {
  CdrVersion version = CdrVersion::kXcdr2;
  dds_qos_t* qos = dds_create_qos();
  uint32_t n = 0;
  dds_data_representation_id_t* values = nullptr;
  if (dds_get_qos(writer, qos) == DDS_RETCODE_OK && dds_qget_data_representation(qos, &n, &values) && n > 0)
    version = values[0] == DDS_DATA_REPRESENTATION_XCDR1 ? CdrVersion::kXcdr1 : CdrVersion::kXcdr2;
  dds_free(values);
  dds_delete_qos(qos);
  return version;
}

// Waits on `waitset` (discovery news, Player::wake) until `target` or a stop; discovery news is taken as it
// comes, so the waitset does not stay triggered.
Status wait_until(std::chrono::steady_clock::time_point target, dds::WaitSet& waitset,
                  bus::Discovery& discovery, const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_acquire)) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= target) return Status::ok();
    // Rounded up: never early.
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(target - now);
    const auto woken = waitset.wait(left);
    if (!woken) return woken.status();
    const auto news = discovery.poll();
    if (!news) return news.status();
  }
  return Status::ok();
}

// The type of each topic from the readers already on the bus (their DCPSSubscription type information,
// through usvt::bus), until every topic has one or `discovery_s` has passed.
Status find_bus_types(const std::map<std::string, std::string>& type_of_topic, double discovery_s,
                      dds_entity_t participant, dds::WaitSet& waitset, bus::Discovery& discovery,
                      std::map<std::string, std::unique_ptr<TopicWriter>>& writers,
                      const std::atomic<bool>& stop) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(discovery_s));
  while (std::chrono::steady_clock::now() < deadline && writers.size() < type_of_topic.size() &&
         !stop.load()) {
    const auto news = discovery.poll();
    if (!news) return news.status();
    for (const auto& [guid, endpoint] : discovery.endpoints()) {
      const std::string& name = endpoint.topic;
      if (endpoint.is_writer || type_of_topic.count(name) == 0 || writers.count(name) != 0) continue;
      auto topic = bus::make_topic(participant, endpoint, dds_time() + DDS_SECS(3));
      if (!topic) continue;  // no type information, or Cyclone cannot use it: the compiled type, later
      auto tw = std::make_unique<TopicWriter>();
      tw->topic = std::move(*topic);
      tw->stats.type_source = "bus reader";
      writers[name] = std::move(tw);
    }
    const auto now = std::chrono::steady_clock::now();
    if (writers.size() < type_of_topic.size() && now < deadline && !stop.load()) {
      // Until discovery news (polled at the top), wake() or the deadline.
      const auto woken = waitset.wait(std::chrono::ceil<std::chrono::milliseconds>(deadline - now));
      if (!woken) return woken.status();
    }
  }
  return Status::ok();
}

// The selected channels of a recording: each topic's type name and durability.
struct Selection {
  std::map<std::string, std::string> type_of_topic;  // topic -> type name
  std::map<std::string, std::string> durability_of_topic;
};

// Opens the recording and warns about what its opening found (a missing summary: read sequentially).
Expected<mcap::Reader> open_recording(const std::string& input) {
  auto reader = mcap::Reader::open(input);
  if (!reader) return reader.status();
  for (const auto& issue : reader->open_issues())
    log::get().warn("{}", issue.to_string());
  if (!reader->has_summary()) {
    log::get().warn(
        "{}: no summary (an interrupted recording?); reading sequentially. `usvt-record recover` "
        "rebuilds the index.",
        input);
  }
  return reader;
}

// The channels to play (a sequential pass fills them in for a file without summary). kNotFound when none
// matches the selection.
Expected<Selection> select_channels(mcap::Reader& reader, const PlayerOptions& options) {
  const auto filter =
      TopicFilter::create(options.topics.empty() && options.regex.empty(), options.topics, options.regex);
  if (!filter) return filter.status();
  if (!reader.has_summary()) {
    mcap::ReadReport scan;
    USVT_RETURN_IF_ERROR(reader.read_sequential(
        {}, [](const mcap::Channel&, const mcap::Message&) { return true; }, scan));
  }
  Selection selection;
  for (const auto& [id, ch] : reader.channels()) {
    if (!filter->matches(ch.topic)) continue;
    std::string type_name;
    const auto t = ch.metadata.find("dds_type");
    if (t != ch.metadata.end()) type_name = t->second;
    const auto sc = reader.schemas().find(ch.schema_id);
    if (type_name.empty() && sc != reader.schemas().end()) type_name = sc->second.name;
    selection.type_of_topic[ch.topic] = type_name;
    const auto d = ch.metadata.find("durability");
    selection.durability_of_topic[ch.topic] = d != ch.metadata.end() ? d->second : "volatile";
  }
  if (selection.type_of_topic.empty())
    return error(StatusCode::kNotFound, options.input + ": no channel matches the selection");
  return selection;
}

// A topic of the compiled usvt type named `type_name` for a topic no bus reader gave a type; null with the
// reason in `stats.skipped` when there is none.
Expected<std::unique_ptr<TopicWriter>> compiled_type_topic(dds_entity_t pp, const std::string& topic,
                                                           const std::string& type_name, PlayerStats& stats) {
  const dds_topic_descriptor_t* desc = compiled_usvt_type(type_name);
  if (desc == nullptr) {
    stats.skipped.push_back(
        topic + ": no reader on the bus announced its type and " +
        (type_name.empty() ? std::string("the recording names no type") : type_name + " is not a usvt type"));
    return std::unique_ptr<TopicWriter>();
  }
  auto tw = std::make_unique<TopicWriter>();
  tw->topic = dds::Entity(dds_create_topic(pp, desc, topic.c_str(), nullptr, nullptr));
  if (!tw->topic.valid()) return dds::dds_error(tw->topic.handle(), "create topic '" + topic + "'");
  tw->stats.type_source = "compiled usvt type";
  return tw;
}

// The writer of one topic: reliable, the recorded durability, keep-all in lockstep.
Status create_writer(dds_entity_t pp, const std::string& topic, const std::string& durability,
                     const PlayerOptions& options, TopicWriter& tw) {
  dds_qos_t* qos = dds_create_qos();
  // Marks the samples as replayed: the stages measure their latency from when they were written here, not
  // from the recorded run's stamps in them (usvt/dds/entry_time.hpp).
  dds_qset_userdata(qos, dds::kPlayerUserData, std::strlen(dds::kPlayerUserData));
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_durability(
      qos, durability == "transient_local" ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (options.lockstep) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, durability == "transient_local" ? 1 : 64);
  }
  tw.writer = dds::Entity(dds_create_writer(pp, tw.topic.handle(), qos, nullptr));
  dds_delete_qos(qos);
  if (!tw.writer.valid()) return dds::dds_error(tw.writer.handle(), "create writer on '" + topic + "'");
  tw.writes = writer_cdr_version(tw.writer.handle());
  auto type = bus::resolve_local_type(tw.topic.handle(), DDS_SECS(2));
  if (type) {
    tw.type = std::move(*type);
  } else {
    log::get().warn("'{}': no type tree ({}); samples stored in another XCDR version fail", topic,
                    type.status().to_string());
  }
  return Status::ok();
}

// A writer for every selected topic with a type (from a bus reader, found before, or else compiled); the
// topics without one are listed in `stats.skipped`.
Status create_writers(dds_entity_t pp, Selection& selection, const PlayerOptions& options,
                      std::map<std::string, std::unique_ptr<TopicWriter>>& writers, PlayerStats& stats) {
  for (const auto& [topic, type_name] : selection.type_of_topic) {
    if (writers.count(topic) == 0) {
      auto compiled = compiled_type_topic(pp, topic, type_name, stats);
      if (!compiled) return compiled.status();
      if (*compiled == nullptr) continue;
      writers[topic] = std::move(*compiled);
    }
    TopicWriter& tw = *writers[topic];
    tw.stats.topic = topic;
    tw.stats.type_name = type_name;
    USVT_RETURN_IF_ERROR(create_writer(pp, topic, selection.durability_of_topic[topic], options, tw));
    log::get().info("playing '{}' as {} (type from the {})", topic, type_name, tw.stats.type_source);
  }
  for (const auto& s : stats.skipped)
    log::get().warn("skipped {}", s);
  return Status::ok();
}

// Lets the readers match, so the first samples are not written into the void: up to `wait_readers_s` in all.
void wait_for_readers(const std::map<std::string, std::unique_ptr<TopicWriter>>& writers,
                      double wait_readers_s, const std::atomic<bool>& stop) {
  const auto match_deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_readers_s);
  for (const auto& [topic, tw] : writers) {
    if (!tw->writer.valid()) continue;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(match_deadline -
                                                                            std::chrono::steady_clock::now());
    if (!dds::wait_for_matched(tw->writer.handle(), true, 1, std::max(left, std::chrono::milliseconds(0)),
                               &stop)
             .is_ok()) {
      log::get().warn("'{}': no reader matched; playing anyway", topic);
    }
  }
}

// One pass over the recording: each message written at its time (paced from the pass's first message, or in
// lockstep acknowledged before the next).
class Pass {
 public:
  Pass(const PlayerOptions& options, std::map<std::string, std::unique_ptr<TopicWriter>>& writers,
       dds::WaitSet& waitset, bus::Discovery& discovery, const std::atomic<bool>& stop, PlayerStats& stats)
      : options_(options),
        writers_(writers),
        waitset_(waitset),
        discovery_(discovery),
        stop_(stop),
        stats_(stats) {}

  Status run(mcap::Reader& reader, const mcap::ReadOptions& read) {
    mcap::ReadReport report;
    const Status st = reader.read_messages(
        read, [&](const mcap::Channel& ch, const mcap::Message& m) { return play_message(ch, m); }, report);
    USVT_RETURN_IF_ERROR(st);
    USVT_RETURN_IF_ERROR(failure_);
    for (const auto& issue : report.issues)
      log::get().warn("{}", issue.to_string());
    return Status::ok();
  }

 private:
  // False ends the pass (a stop, or a failure in failure_).
  bool play_message(const mcap::Channel& ch, const mcap::Message& m) {
    TopicWriter& tw = *writers_.at(ch.topic);
    const std::uint64_t t = m.publish_time != 0 ? m.publish_time : m.log_time;
    if (first_) {
      base_time_ = t;
      base_wall_ = std::chrono::steady_clock::now();
      first_ = false;
    }
    if (!options_.lockstep && t > base_time_) {
      const auto offset =
          std::chrono::duration<double>(static_cast<double>(t - base_time_) * 1e-9 / options_.rate);
      const Status waited =
          wait_until(base_wall_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(offset),
                     waitset_, discovery_, stop_);
      if (!waited.is_ok()) {
        failure_ = waited;
        return false;
      }
    }
    if (stop_.load()) return false;
    const Status w = write_sample(tw, m.data);
    if (!w.is_ok()) {
      if (tw.stats.failed == 0) log::get().warn("'{}': {}", ch.topic, w.to_string());
      ++tw.stats.failed;
      return true;
    }
    ++tw.stats.messages;
    ++stats_.messages;
    if (options_.lockstep) {
      const dds_return_t rc = dds_wait_for_acks(tw.writer.handle(), DDS_SECS(30));
      if (rc != DDS_RETCODE_OK) {
        failure_ = dds::dds_error(rc, "lockstep: readers of '" + ch.topic + "' did not acknowledge");
        return false;
      }
    }
    return true;
  }

  // Writes the stored bytes, re-encoded first when stored in another XCDR version than the writer's.
  Status write_sample(TopicWriter& tw, const std::vector<std::uint8_t>& data) {
    const auto version = cdr_version(data.data(), data.size());
    if (!version || *version == tw.writes) return write_raw_cdr(tw.writer.handle(), data.data(), data.size());
    if (!tw.type)
      return error(StatusCode::kUnsupported,
                   "sample stored in another XCDR version and no type tree to convert it");
    const auto converted = transcode_cdr(data.data(), data.size(), *tw.type, tw.writes);
    if (!converted) return converted.status();
    USVT_RETURN_IF_ERROR(write_raw_cdr(tw.writer.handle(), converted->data(), converted->size()));
    ++tw.stats.restored;
    return Status::ok();
  }

  const PlayerOptions& options_;
  std::map<std::string, std::unique_ptr<TopicWriter>>& writers_;
  dds::WaitSet& waitset_;
  bus::Discovery& discovery_;
  const std::atomic<bool>& stop_;
  PlayerStats& stats_;
  bool first_ = true;
  std::uint64_t base_time_ = 0;
  std::chrono::steady_clock::time_point base_wall_ = std::chrono::steady_clock::now();
  Status failure_;
};

}  // namespace

// Makes `waitset` the one Player::wake() triggers while it lives.
class Player::WakeRegistration {
 public:
  WakeRegistration(Player& player, dds::WaitSet& waitset) : player_(player) {
    const std::lock_guard<std::mutex> lock(player_.mutex_);
    player_.waitset_ = &waitset;
  }
  ~WakeRegistration() {
    const std::lock_guard<std::mutex> lock(player_.mutex_);
    player_.waitset_ = nullptr;
  }
  WakeRegistration(const WakeRegistration&) = delete;
  WakeRegistration& operator=(const WakeRegistration&) = delete;

 private:
  Player& player_;
};

void Player::wake() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (waitset_ != nullptr) waitset_->wake();
}

Expected<PlayerStats> Player::play(const PlayerOptions& options, const std::atomic<bool>& stop) {
  if (options.rate <= 0.0) return error(StatusCode::kInvalidArgument, "--rate must be > 0");
  auto reader = open_recording(options.input);
  if (!reader) return reader.status();
  auto selection = select_channels(*reader, options);
  if (!selection) return selection.status();

  auto participant = dds::Participant::create({options.domain, options.dds_config});
  if (!participant) return participant.status();
  const dds_entity_t pp = participant->handle();

  // Readers and their types through usvt::bus, as usvt-spy finds them; the waits (discovery, pacing) are on a
  // waitset that discovery news and wake() trigger.
  auto discovery = bus::Discovery::create(pp);
  if (!discovery) return discovery.status();
  auto waitset = dds::WaitSet::create(*participant);
  if (!waitset) return waitset.status();
  USVT_RETURN_IF_ERROR(discovery->attach(*waitset, 0));
  const WakeRegistration registration(*this, *waitset);
  std::map<std::string, std::unique_ptr<TopicWriter>> writers;
  USVT_RETURN_IF_ERROR(
      find_bus_types(selection->type_of_topic, options.discovery_s, pp, *waitset, *discovery, writers, stop));

  PlayerStats stats;
  USVT_RETURN_IF_ERROR(create_writers(pp, *selection, options, writers, stats));
  wait_for_readers(writers, options.wait_readers_s, stop);

  const auto first_time = reader->statistics() ? reader->statistics()->message_start_time : 0;
  mcap::ReadOptions read;
  read.start_time = first_time + static_cast<std::uint64_t>(std::max(0.0, options.start_offset_s) * 1e9);
  read.channel_filter = [&](const mcap::Channel& ch) {
    const auto w = writers.find(ch.topic);
    return w != writers.end() && w->second->writer.valid();
  };
  const auto started = std::chrono::steady_clock::now();
  do {
    Pass pass(options, writers, *waitset, *discovery, stop, stats);
    USVT_RETURN_IF_ERROR(pass.run(*reader, read));
    ++stats.loops;
  } while (options.loop && !stop.load());
  for (auto& [topic, tw] : writers) {
    if (tw->writer.valid()) (void)dds_wait_for_acks(tw->writer.handle(), DDS_SECS(5));
    stats.topics.push_back(tw->stats);
  }
  stats.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return stats;
}

}  // namespace usvt::record
