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

namespace usvt::record {

namespace {

struct TopicWriter {
  dds::Entity topic;
  dds::Entity writer;
  PlayedTopic stats;
};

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
  auto reader = mcap::Reader::open(options.input);
  if (!reader) return reader.status();
  auto& log = log::get();
  for (const auto& issue : reader->open_issues())
    log.warn("{}", issue.to_string());
  if (!reader->has_summary()) {
    log.warn(
        "{}: no summary (an interrupted recording?); reading sequentially. `usvt-record recover` "
        "rebuilds the index.",
        options.input);
  }
  const auto filter =
      TopicFilter::create(options.topics.empty() && options.regex.empty(), options.topics, options.regex);
  if (!filter) return filter.status();
  auto selected = [&](const std::string& topic) { return filter->matches(topic); };

  // Channels to play (a sequential pass fills them in for a file without summary).
  std::map<std::string, std::string> type_of_topic;  // topic -> type name
  std::map<std::string, std::string> durability_of_topic;
  auto learn_channels = [&] {
    for (const auto& [id, ch] : reader->channels()) {
      if (!selected(ch.topic)) continue;
      std::string type_name;
      const auto t = ch.metadata.find("dds_type");
      if (t != ch.metadata.end()) type_name = t->second;
      const auto sc = reader->schemas().find(ch.schema_id);
      if (type_name.empty() && sc != reader->schemas().end()) type_name = sc->second.name;
      type_of_topic[ch.topic] = type_name;
      const auto d = ch.metadata.find("durability");
      durability_of_topic[ch.topic] = d != ch.metadata.end() ? d->second : "volatile";
    }
  };
  if (!reader->has_summary()) {
    mcap::ReadReport scan;
    USVT_RETURN_IF_ERROR(reader->read_sequential(
        {}, [](const mcap::Channel&, const mcap::Message&) { return true; }, scan));
  }
  learn_channels();
  if (type_of_topic.empty())
    return error(StatusCode::kNotFound, options.input + ": no channel matches the selection");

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
      find_bus_types(type_of_topic, options.discovery_s, pp, *waitset, *discovery, writers, stop));

  PlayerStats stats;
  for (const auto& [topic, type_name] : type_of_topic) {
    if (writers.count(topic) == 0) {
      const dds_topic_descriptor_t* desc = compiled_usvt_type(type_name);
      if (desc == nullptr) {
        stats.skipped.push_back(topic + ": no reader on the bus announced its type and " +
                                (type_name.empty() ? std::string("the recording names no type")
                                                   : type_name + " is not a usvt type"));
        continue;
      }
      auto tw = std::make_unique<TopicWriter>();
      tw->topic = dds::Entity(dds_create_topic(pp, desc, topic.c_str(), nullptr, nullptr));
      if (!tw->topic.valid()) return dds::dds_error(tw->topic.handle(), "create topic '" + topic + "'");
      tw->stats.type_source = "compiled usvt type";
      writers[topic] = std::move(tw);
    }
    TopicWriter& tw = *writers[topic];
    tw.stats.topic = topic;
    tw.stats.type_name = type_name;
    dds_qos_t* qos = dds_create_qos();
    // Marks the samples as replayed: the stages measure their latency from when they were written here, not
    // from the recorded run's stamps in them (usvt/dds/entry_time.hpp).
    dds_qset_userdata(qos, dds::kPlayerUserData, std::strlen(dds::kPlayerUserData));
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
    dds_qset_durability(qos, durability_of_topic[topic] == "transient_local" ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                             : DDS_DURABILITY_VOLATILE);
    if (options.lockstep) {
      dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    } else {
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, durability_of_topic[topic] == "transient_local" ? 1 : 64);
    }
    tw.writer = dds::Entity(dds_create_writer(pp, tw.topic.handle(), qos, nullptr));
    dds_delete_qos(qos);
    if (!tw.writer.valid()) return dds::dds_error(tw.writer.handle(), "create writer on '" + topic + "'");
    log.info("playing '{}' as {} (type from the {})", topic, type_name, tw.stats.type_source);
  }
  for (const auto& s : stats.skipped)
    log.warn("skipped {}", s);
  // Let the readers match, so the first samples are not written into the void.
  const auto match_deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(options.wait_readers_s);
  for (auto& [topic, tw] : writers) {
    if (!tw->writer.valid()) continue;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(match_deadline -
                                                                            std::chrono::steady_clock::now());
    if (!dds::wait_for_matched(tw->writer.handle(), true, 1, std::max(left, std::chrono::milliseconds(0)),
                               &stop)
             .is_ok()) {
      log.warn("'{}': no reader matched; playing anyway", topic);
    }
  }

  const auto first_time = reader->statistics() ? reader->statistics()->message_start_time : 0;
  mcap::ReadOptions read;
  read.start_time = first_time + static_cast<std::uint64_t>(std::max(0.0, options.start_offset_s) * 1e9);
  read.channel_filter = [&](const mcap::Channel& ch) {
    const auto w = writers.find(ch.topic);
    return w != writers.end() && w->second->writer.valid();
  };
  const auto started = std::chrono::steady_clock::now();
  Status failure;
  do {
    bool first = true;
    std::uint64_t base_time = 0;
    auto base_wall = std::chrono::steady_clock::now();
    mcap::ReadReport report;
    const Status st = reader->read_messages(
        read,
        [&](const mcap::Channel& ch, const mcap::Message& m) {
          TopicWriter& tw = *writers.at(ch.topic);
          const std::uint64_t t = m.publish_time != 0 ? m.publish_time : m.log_time;
          if (first) {
            base_time = t;
            base_wall = std::chrono::steady_clock::now();
            first = false;
          }
          if (!options.lockstep && t > base_time) {
            const auto offset =
                std::chrono::duration<double>(static_cast<double>(t - base_time) * 1e-9 / options.rate);
            const Status waited = wait_until(
                base_wall + std::chrono::duration_cast<std::chrono::steady_clock::duration>(offset), *waitset,
                *discovery, stop);
            if (!waited.is_ok()) {
              failure = waited;
              return false;
            }
          }
          if (stop.load()) return false;
          const Status w = write_raw_cdr(tw.writer.handle(), m.data.data(), m.data.size());
          if (!w.is_ok()) {
            if (tw.stats.failed == 0) log.warn("'{}': {}", ch.topic, w.to_string());
            ++tw.stats.failed;
            return true;
          }
          ++tw.stats.messages;
          ++stats.messages;
          if (options.lockstep) {
            const dds_return_t rc = dds_wait_for_acks(tw.writer.handle(), DDS_SECS(30));
            if (rc != DDS_RETCODE_OK) {
              failure = dds::dds_error(rc, "lockstep: readers of '" + ch.topic + "' did not acknowledge");
              return false;
            }
          }
          return true;
        },
        report);
    USVT_RETURN_IF_ERROR(st);
    USVT_RETURN_IF_ERROR(failure);
    for (const auto& issue : report.issues)
      log.warn("{}", issue.to_string());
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
