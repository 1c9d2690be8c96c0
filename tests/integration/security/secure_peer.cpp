// Test peer for the DDS Security tests: one participant with the given Cyclone configuration (an identity's
// cyclonedds.xml, or a plain one), acting on usvt/track/tracks.
// Usage:
//   usvt_test_secure_peer publish DOMAIN CONFIG READERS LINGER_MS
//     waits for READERS matched readers, writes one TrackList, waits for the acks, then checks for LINGER_MS
//     that no further reader matches (exit 0), exit 10 if one does.
//   usvt_test_secure_peer expect DOMAIN CONFIG TIMEOUT_MS
//     exit 0 once the TrackList written by `publish` arrives within TIMEOUT_MS.
//   usvt_test_secure_peer refuse DOMAIN CONFIG WINDOW_MS
//     exit 0 if within WINDOW_MS no writer matches and no sample arrives, 10 otherwise.
//   usvt_test_secure_peer stream DOMAIN CONFIG COUNT / latency DOMAIN CONFIG COUNT
//     one-hop cost measurement on one host: `stream` writes COUNT TrackLists of 50 tracks stamped with the
//     monotonic clock, one at a time (each acknowledged before the next); `latency` prints the median and
//     90th percentile of receive time minus stamp in microseconds.
//   usvt_test_secure_peer forbid-write DOMAIN CONFIG WINDOW_MS
//     exit 0 if creating the topic or writer is refused by security, or if a created writer matches no reader
//     within WINDOW_MS; 10 if it matches one.
//   usvt_test_secure_peer observe DOMAIN CONFIG expect|refuse
//     reads usvt/track/tracks from the running pipeline: prints "ready" on stdout once its reader exists and
//     stops when stdin is closed, then prints "tracklists N first_frame F last_frame L matched_writers M" (M:
//     writers matched at any time). expect: exit 0 if N > 0 and M > 0; refuse: exit 0 if N == 0 and M == 0.
//   usvt_test_secure_peer forbid-create DOMAIN CONFIG
//     with the detector's identity: creating the detections topic and writer must succeed (the identity is
//     valid), creating the tracks topic or a writer on it must fail with DDS_RETCODE_NOT_ALLOWED_BY_SECURITY
//     (exit 0); 10 if both succeed.
// Other exit codes: 2 usage, 3.. setup failure (printed to stderr).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "usvt/common/log.hpp"
#include "usvt/dds/types.hpp"

namespace {

constexpr std::uint64_t kTrackId = 4711;
constexpr const char* kTrackerName = "secure-test";

using Clock = std::chrono::steady_clock;

int fail(int code, const std::string& what) {
  std::fprintf(stderr, "secure_peer: %s\n", what.c_str());
  return code;
}

int publish(const usvt::dds::Participant& participant, std::uint32_t readers,
            std::chrono::milliseconds linger) {
  auto topic = usvt::dds::Topic<usvt_msg_TrackList>::create(participant, usvt::dds::topics::kTracks);
  if (!topic) return fail(4, "topic: " + topic.status().message());
  auto writer =
      usvt::dds::Writer<usvt_msg_TrackList>::create(participant, *topic, usvt::dds::QosProfile::kReliable);
  if (!writer) return fail(5, "writer: " + writer.status().message());
  if (!writer->wait_for_readers(readers, std::chrono::seconds(20)).is_ok())
    return fail(6, "readers did not match");
  usvt_msg_Track track{};
  track.id = kTrackId;
  track.class_id = 3;
  track.hits = 12;
  usvt_msg_TrackList list{};
  std::snprintf(list.tracker, sizeof(list.tracker), "%s", kTrackerName);
  list.header.frame = 1;
  list.tracks._buffer = &track;
  list.tracks._length = 1;
  list.tracks._maximum = 1;
  if (!writer->write(list).is_ok()) return fail(7, "write failed");
  if (dds_wait_for_acks(writer->handle(), DDS_SECS(20)) != DDS_RETCODE_OK) return fail(8, "no acks");
  // A further match within the window means a participant that should have been refused got in.
  if (writer->wait_for_readers(readers + 1, linger).is_ok()) return fail(10, "an extra reader matched");
  return 0;
}

// Waits up to `timeout` for a TrackList; true when one with the test's content arrived.
bool receive(usvt::dds::Reader<usvt_msg_TrackList>& reader, const usvt::dds::Participant& participant,
             std::chrono::milliseconds timeout) {
  auto waitset = usvt::dds::WaitSet::create(participant);
  if (!waitset) return false;
  if (!waitset->attach_reader(reader.handle(), 1).is_ok()) return false;
  const auto deadline = Clock::now() + timeout;
  std::vector<usvt::dds::Owned<usvt_msg_TrackList>> samples;
  while (Clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (!waitset->wait(left)) return false;
    if (!reader.take(samples)) return false;
    for (const auto& sample : samples) {
      const usvt_msg_TrackList& list = sample.get();
      if (std::strcmp(list.tracker, kTrackerName) == 0 && list.tracks._length == 1 &&
          list.tracks._buffer[0].id == kTrackId)
        return true;
    }
    samples.clear();
  }
  return false;
}

int subscribe(const usvt::dds::Participant& participant, bool expect, std::chrono::milliseconds window) {
  auto topic = usvt::dds::Topic<usvt_msg_TrackList>::create(participant, usvt::dds::topics::kTracks);
  if (!topic) return fail(4, "topic: " + topic.status().message());
  auto reader =
      usvt::dds::Reader<usvt_msg_TrackList>::create(participant, *topic, usvt::dds::QosProfile::kReliable);
  if (!reader) return fail(5, "reader: " + reader.status().message());
  const bool received = receive(*reader, participant, window);
  if (expect) return received ? 0 : fail(10, "no TrackList within the timeout");
  auto matched = reader->matched_writers();
  if (!matched) return fail(6, "matched status: " + matched.status().message());
  if (received || *matched > 0)
    return fail(10, "refused reader got " + std::string(received ? "a sample" : "no sample") + " and " +
                        std::to_string(*matched) + " matched writer(s)");
  std::fprintf(stderr, "secure_peer: no match and no sample within %lld ms\n",
               static_cast<long long>(window.count()));
  return 0;
}

int forbid_write(const usvt::dds::Participant& participant, std::chrono::milliseconds window) {
  // Raw C API: the return code itself is the evidence.
  const dds_entity_t topic = dds_create_topic(participant.handle(), &usvt_msg_TrackList_desc,
                                              usvt::dds::topics::kTracks, nullptr, nullptr);
  if (topic == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    std::fprintf(stderr, "secure_peer: topic creation refused: %s\n", dds_strretcode(topic));
    return 0;
  }
  if (topic < 0) return fail(4, std::string("topic: ") + dds_strretcode(topic));
  const dds_entity_t writer = dds_create_writer(participant.handle(), topic, nullptr, nullptr);
  if (writer == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    std::fprintf(stderr, "secure_peer: writer creation refused: %s\n", dds_strretcode(writer));
    return 0;
  }
  if (writer < 0) return fail(5, std::string("writer: ") + dds_strretcode(writer));
  if (usvt::dds::wait_for_matched(writer, true, 1, window).is_ok())
    return fail(10, "forbidden writer matched");
  std::fprintf(stderr, "secure_peer: writer created but matched no reader within %lld ms\n",
               static_cast<long long>(window.count()));
  return 0;
}

// Counts TrackLists until stdin is closed (the test's signal that the run is over): waits on the reader and
// on the waitset's guard, which a thread blocked on stdin triggers at end of file.
int observe(const usvt::dds::Participant& participant, bool expect) {
  auto topic = usvt::dds::Topic<usvt_msg_TrackList>::create(participant, usvt::dds::topics::kTracks);
  if (!topic) return fail(4, "topic: " + topic.status().message());
  auto reader = usvt::dds::Reader<usvt_msg_TrackList>::create(participant, *topic,
                                                              usvt::dds::QosProfile::kReliable, 256);
  if (!reader) return fail(5, "reader: " + reader.status().message());
  auto waitset = usvt::dds::WaitSet::create(participant);
  if (!waitset || !waitset->attach_reader(reader->handle(), 1).is_ok()) return fail(6, "waitset");
  std::printf("ready\n");
  std::fflush(stdout);
  std::thread stdin_watch([&waitset] {
    char buffer[256];
    while (::read(STDIN_FILENO, buffer, sizeof buffer) > 0) {
    }
    waitset->wake();
  });
  std::uint64_t lists = 0;
  std::uint32_t first_frame = 0, last_frame = 0;
  std::vector<usvt::dds::Owned<usvt_msg_TrackList>> samples;
  bool stop = false;
  int status = 0;
  while (!stop) {
    // The timeout only bounds a test whose driver died; the driver closes stdin when the run is over.
    auto triggered = waitset->wait(std::chrono::minutes(5));
    if (!triggered) {
      status = fail(7, "wait: " + triggered.status().message());
      break;
    }
    stop = triggered->empty();
    for (const auto id : *triggered)
      stop = stop || id == usvt::dds::WaitSet::kWakeId;
    // Take what is there in every round, also the last one: samples may arrive together with the stop.
    while (true) {
      auto n = reader->take(samples);
      if (!n) {
        status = fail(8, "take: " + n.status().message());
        break;
      }
      if (*n == 0) break;
      for (const auto& sample : samples) {
        const std::uint32_t frame = sample.get().header.frame;
        if (lists == 0) first_frame = frame;
        last_frame = frame;
        ++lists;
      }
      samples.clear();
    }
    if (status != 0) break;
  }
  stdin_watch.join();
  if (status != 0) return status;
  dds_subscription_matched_status_t matched{};
  if (dds_get_subscription_matched_status(reader->handle(), &matched) != DDS_RETCODE_OK)
    return fail(9, "matched status");
  std::printf("tracklists %llu first_frame %u last_frame %u matched_writers %u\n",
              static_cast<unsigned long long>(lists), first_frame, last_frame, matched.total_count);
  std::fflush(stdout);
  const bool got_data = lists > 0 || matched.total_count > 0;
  if (expect) return lists > 0 && matched.total_count > 0 ? 0 : fail(10, "no TrackList from the pipeline");
  return got_data ? fail(10, "a refused reader matched or received TrackLists") : 0;
}

int forbid_create(const usvt::dds::Participant& participant) {
  // The identity itself is valid: its own output topic and writer are created.
  const dds_entity_t own_topic = dds_create_topic(participant.handle(), &usvt_msg_Detections2D_desc,
                                                  usvt::dds::topics::kDetections, nullptr, nullptr);
  if (own_topic < 0) return fail(4, std::string("detections topic: ") + dds_strretcode(own_topic));
  const dds_entity_t own_writer = dds_create_writer(participant.handle(), own_topic, nullptr, nullptr);
  if (own_writer < 0) return fail(5, std::string("detections writer: ") + dds_strretcode(own_writer));
  const dds_entity_t topic = dds_create_topic(participant.handle(), &usvt_msg_TrackList_desc,
                                              usvt::dds::topics::kTracks, nullptr, nullptr);
  if (topic == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    std::printf("tracks topic refused: %s (detections writer created)\n", dds_strretcode(topic));
    return 0;
  }
  if (topic < 0) return fail(6, std::string("tracks topic: ") + dds_strretcode(topic));
  const dds_entity_t writer = dds_create_writer(participant.handle(), topic, nullptr, nullptr);
  if (writer == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    std::printf("tracks writer refused: %s (detections writer created)\n", dds_strretcode(writer));
    return 0;
  }
  if (writer < 0) return fail(7, std::string("tracks writer: ") + dds_strretcode(writer));
  return fail(10, "the detector's identity created a writer on " + std::string(usvt::dds::topics::kTracks));
}

constexpr std::size_t kStreamTracks = 50;

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

int stream(const usvt::dds::Participant& participant, int count) {
  auto topic = usvt::dds::Topic<usvt_msg_TrackList>::create(participant, usvt::dds::topics::kTracks);
  if (!topic) return fail(4, "topic: " + topic.status().message());
  auto writer =
      usvt::dds::Writer<usvt_msg_TrackList>::create(participant, *topic, usvt::dds::QosProfile::kReliable);
  if (!writer) return fail(5, "writer: " + writer.status().message());
  if (!writer->wait_for_readers(1, std::chrono::seconds(20)).is_ok()) return fail(6, "reader did not match");
  std::vector<usvt_msg_Track> tracks(kStreamTracks);
  for (std::size_t i = 0; i < tracks.size(); ++i)
    tracks[i].id = i + 1;
  usvt_msg_TrackList list{};
  list.tracks._buffer = tracks.data();
  list.tracks._length = static_cast<std::uint32_t>(tracks.size());
  list.tracks._maximum = list.tracks._length;
  for (int i = 0; i < count; ++i) {
    list.header.seq = static_cast<std::uint64_t>(i);
    list.header.stamp_ns = monotonic_ns();
    if (!writer->write(list).is_ok()) return fail(7, "write failed");
    if (dds_wait_for_acks(writer->handle(), DDS_SECS(5)) != DDS_RETCODE_OK) return fail(8, "no acks");
  }
  return 0;
}

int latency(const usvt::dds::Participant& participant, std::size_t count) {
  auto topic = usvt::dds::Topic<usvt_msg_TrackList>::create(participant, usvt::dds::topics::kTracks);
  if (!topic) return fail(4, "topic: " + topic.status().message());
  auto reader =
      usvt::dds::Reader<usvt_msg_TrackList>::create(participant, *topic, usvt::dds::QosProfile::kReliable);
  if (!reader) return fail(5, "reader: " + reader.status().message());
  auto waitset = usvt::dds::WaitSet::create(participant);
  if (!waitset || !waitset->attach_reader(reader->handle(), 1).is_ok()) return fail(6, "waitset");
  std::vector<double> micros;
  std::vector<usvt::dds::Owned<usvt_msg_TrackList>> samples;
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (micros.size() < count && Clock::now() < deadline) {
    if (!waitset->wait(std::chrono::seconds(1))) return fail(7, "wait failed");
    if (!reader->take(samples)) return fail(8, "take failed");
    const std::int64_t now = monotonic_ns();
    for (const auto& sample : samples)
      micros.push_back(static_cast<double>(now - sample.get().header.stamp_ns) / 1e3);
    samples.clear();
  }
  if (micros.size() < count) return fail(10, "only " + std::to_string(micros.size()) + " samples arrived");
  std::sort(micros.begin(), micros.end());
  std::printf("samples %zu median_us %.1f p90_us %.1f\n", micros.size(), micros[micros.size() / 2],
              micros[micros.size() * 9 / 10]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return fail(2, "usage: see the comment at the top of secure_peer.cpp");
  usvt::log::init("secure_peer");
  const std::string mode = argv[1];
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[2]));
  auto participant = usvt::dds::Participant::create({domain, argv[3]});
  if (!participant) return fail(3, "participant: " + participant.status().message());
  if (mode == "forbid-create" && argc == 4) return forbid_create(*participant);
  if (mode == "observe" && argc == 5) {
    const std::string expectation = argv[4];
    if (expectation != "expect" && expectation != "refuse") return fail(2, "observe: expect or refuse");
    return observe(*participant, expectation == "expect");
  }
  if (argc < 5) return fail(2, "usage: see the comment at the top of secure_peer.cpp");
  const std::chrono::milliseconds ms(std::atoll(argv[4]));
  if (mode == "publish" && argc == 6)
    return publish(*participant, static_cast<std::uint32_t>(std::atoi(argv[4])),
                   std::chrono::milliseconds(std::atoll(argv[5])));
  if (mode == "expect") return subscribe(*participant, true, ms);
  if (mode == "refuse") return subscribe(*participant, false, ms);
  if (mode == "stream") return stream(*participant, std::atoi(argv[4]));
  if (mode == "latency") return latency(*participant, static_cast<std::size_t>(std::atoll(argv[4])));
  if (mode == "forbid-write") return forbid_write(*participant, ms);
  return fail(2, "unknown mode or argument count for '" + mode + "'");
}
