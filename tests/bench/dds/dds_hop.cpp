// DDS hop benchmark between two processes (this one and a forked pong):
//  - one-way publish->receive latency (round trip / 2, as ddsperf reports it) for a small sample, a
//  5,000-point
//    radar scan, a 1080p-JPEG-sized (400 KiB) and a raw 1080p BGR8 (6,220,800 B) CameraImage;
//  - throughput of a back-to-back stream of each image size (frames/s and MB/s received, frames lost).
// For each payload it also prints whether Cyclone attached the writer to iceoryx shared memory
// (dds_is_shared_memory_available) and how many UDP datagrams the host sent per sample (/proc/net/snmp; exact
// only when the benchmark runs in its own network namespace, as run_hop_bench.sh does when it can).
//   usvt-bench-dds-hop [--config FILE] [--domain N] [--rounds N] [--payloads a,b,...]   (forks its own pong)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dds/ddsc/dds_loan_api.h"
#include "usvt/dds/convert.hpp"
#include "usvt/runtime/health.hpp"

namespace {

using usvt::dds::Owned;
using usvt::dds::Participant;
using usvt::dds::QosProfile;
using usvt::dds::Reader;
using usvt::dds::Topic;
using usvt::dds::WaitSet;
using usvt::dds::Writer;

constexpr int kDepth = 16;
constexpr std::uint32_t kImageWidthPx = 1920;
constexpr std::uint32_t kImageHeightPx = 1080;
constexpr std::size_t kJpegBytes = 400 * 1024;
constexpr std::size_t kBgrBytes = std::size_t{kImageWidthPx} * kImageHeightPx * 3;

// Host-wide UDP datagrams sent so far (Udp: OutDatagrams of /proc/net/snmp), or -1 if unreadable.
long long udp_out_datagrams() {
  std::ifstream in("/proc/net/snmp");
  std::string header, values;
  while (std::getline(in, header)) {
    if (header.rfind("Udp: ", 0) != 0 || !std::getline(in, values)) continue;
    std::istringstream names(header), numbers(values);
    std::string name, number;
    while (names >> name && numbers >> number)
      if (name == "OutDatagrams") return std::atoll(number.c_str());
  }
  return -1;
}

double per_sample(long long before, long long after, std::size_t samples) {
  if (before < 0 || after < 0 || samples == 0) return -1.0;
  return static_cast<double>(after - before) / static_cast<double>(samples);
}

bool fail(const std::string& what) {
  std::fprintf(stderr, "usvt-bench-dds-hop: %s\n", what.c_str());
  return false;
}

// What the pong does with a sample (carried in a field the payload does not otherwise use here).
enum Mode : std::uint32_t { kEcho = 0, kStream = 1, kStreamLast = 2, kQuit = 3 };

// Per-type access to the sample index and mode fields.
std::uint64_t& index_of(usvt_msg_EndOfSequence& s) {
  return s.imu_samples;
}
std::uint64_t& mode_of(usvt_msg_EndOfSequence& s) {
  return s.gps_fixes;
}
std::uint64_t& index_of(usvt_msg_RadarScan& s) {
  return s.header.seq;
}
std::uint32_t& mode_of(usvt_msg_RadarScan& s) {
  return s.header.frame;
}
std::uint64_t& index_of(usvt_msg_CameraImage& s) {
  return s.header.seq;
}
std::uint32_t& mode_of(usvt_msg_CameraImage& s) {
  return s.header.frame;
}
// The pong's answer to kStreamLast: how many stream samples it received.
std::int64_t& received_of(usvt_msg_CameraImage& s) {
  return s.header.stamp_ns;
}

template <typename T>
struct Endpoints {
  Writer<T> writer;
  Reader<T> reader;
  WaitSet ws;
};

// Writer on bench/<name>/<out>, reader on bench/<name>/<in>, both reliable keep-last kDepth.
template <typename T>
bool open(const Participant& p, const std::string& name, const char* out, const char* in,
          std::vector<Endpoints<T>>& into) {
  auto out_topic = Topic<T>::create(p, "bench/" + name + "/" + out);
  auto in_topic = Topic<T>::create(p, "bench/" + name + "/" + in);
  if (!in_topic || !out_topic) return fail("cannot create the topics of " + name);
  auto writer = Writer<T>::create(p, *out_topic, QosProfile::kReliable, kDepth);
  auto reader = Reader<T>::create(p, *in_topic, QosProfile::kReliable, kDepth);
  auto ws = WaitSet::create(p);
  if (!writer) return fail(writer.status().to_string());
  if (!reader) return fail(reader.status().to_string());
  if (!ws || !ws->attach_reader(reader->handle(), 1).is_ok())
    return fail("cannot create the waitset of " + name);
  if (!writer->wait_for_readers(1, std::chrono::seconds(20)).is_ok())
    return fail(name + ": no reader matched");
  if (!reader->wait_for_writers(1, std::chrono::seconds(20)).is_ok())
    return fail(name + ": no writer matched");
  into.push_back({std::move(*writer), std::move(*reader), std::move(*ws)});
  return true;
}

// Takes samples until one with index `index` arrives (older echoes are dropped) or `timeout` passes.
template <typename T>
bool await_index(Endpoints<T>& e, std::uint64_t index, std::chrono::milliseconds timeout, Owned<T>& out) {
  const std::int64_t deadline = usvt::runtime::monotonic_ns() + timeout.count() * 1000000;
  std::vector<Owned<T>> samples;
  for (;;) {
    const std::int64_t left_ns = deadline - usvt::runtime::monotonic_ns();
    if (left_ns <= 0) return false;
    auto woke = e.ws.wait(std::chrono::milliseconds(left_ns / 1000000 + 1));
    if (!woke) return false;
    samples.clear();
    if (!e.reader.take(samples, kDepth)) return false;
    for (auto& s : samples) {
      if (index_of(s.get()) == index) {
        out = std::move(s);
        return true;
      }
    }
  }
}

// Keeps the pong's endpoints until the ping has closed its writer: deleting our writer right after the last
// echo can lose that echo on the shared-memory path (the reader drops chunks of a writer it no longer knows).
template <typename T>
int linger(Endpoints<T>& e) {
  (void)dds_wait_for_acks(e.writer.handle(), DDS_SECS(10));
  const std::int64_t deadline = usvt::runtime::monotonic_ns() + 10'000'000'000;
  while (usvt::runtime::monotonic_ns() < deadline) {
    auto writers = e.reader.matched_writers();
    if (!writers || *writers == 0) return 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return 0;
}

// Pong side of one payload: echoes kEcho samples, counts kStream ones, answers kStreamLast with the count,
// and returns after echoing kQuit.
template <typename T>
int pong(const Participant& p, const std::string& name) {
  std::vector<Endpoints<T>> e;
  if (!open(p, name, "pong", "ping", e)) return 2;
  std::int64_t streamed = 0;
  std::vector<Owned<T>> samples;
  for (;;) {
    auto woke = e[0].ws.wait(std::chrono::seconds(30));
    if (!woke || woke->empty()) return 3;
    samples.clear();
    if (!e[0].reader.take(samples, kDepth)) return 3;
    for (auto& s : samples) {
      const auto mode = static_cast<Mode>(mode_of(s.get()));
      if (mode == kStream || mode == kStreamLast) ++streamed;
      if (mode == kStream) continue;
      if constexpr (std::is_same_v<T, usvt_msg_CameraImage>) {
        if (mode == kStreamLast) {
          received_of(s.get()) = streamed;
          streamed = 0;
        }
      }
      if (!e[0].writer.write(s.get()).is_ok()) return 4;
      if (mode == kQuit) return linger(e[0]);
    }
  }
}

// Round trips of `sample`; the warm-up resends a sample whose echo does not come within 250 ms (a sample
// written right after matching can be lost on the shared-memory path: see docs/performance.md).
template <typename T>
bool latency(Endpoints<T>& e, const std::string& name, T sample, int rounds, std::size_t bytes,
             std::uint64_t& next_index) {
  std::vector<double> one_way_us;
  const int warmup = std::max(10, rounds / 20);
  int resent = 0;
  long long udp_before = -1;
  mode_of(sample) = kEcho;
  for (int i = 0; i < rounds + warmup; ++i) {
    if (i == warmup) udp_before = udp_out_datagrams();
    index_of(sample) = next_index++;
    Owned<T> echo;
    for (bool got = false; !got;) {
      const std::int64_t t0 = usvt::runtime::monotonic_ns();
      if (!e.writer.write(sample).is_ok()) return fail(name + ": write failed");
      got = await_index(e, index_of(sample), std::chrono::milliseconds(i < warmup ? 250 : 10000), echo);
      if (!got && (i >= warmup || ++resent > 40)) return fail(name + ": no echo");
      const std::int64_t t1 = usvt::runtime::monotonic_ns();
      if (got && i >= warmup) one_way_us.push_back(static_cast<double>(t1 - t0) * 1e-3 / 2.0);
    }
  }
  const double udp = per_sample(udp_before, udp_out_datagrams(), 2 * one_way_us.size());
  std::sort(one_way_us.begin(), one_way_us.end());
  const auto at = [&](double q) { return one_way_us[static_cast<std::size_t>(q * (one_way_us.size() - 1))]; };
  std::printf(
      "latency  %-10s %9zu B  rounds %5zu  one-way median %9.1f us  p99 %9.1f us  shm %-3s  loan %-3s  "
      "udp/sample %6.1f  warm-up resends %d\n",
      name.c_str(), bytes, one_way_us.size(), at(0.5), at(0.99),
      dds_is_shared_memory_available(e.writer.handle()) ? "yes" : "no",
      dds_is_loan_available(e.writer.handle()) ? "yes" : "no", udp, resent);
  return true;
}

// Back-to-back stream of `count` images; the last one asks the pong how many it received.
bool stream(Endpoints<usvt_msg_CameraImage>& e, const std::string& name, usvt_msg_CameraImage image,
            std::uint64_t count, std::uint64_t& next_index) {
  const long long udp_before = udp_out_datagrams();
  const std::int64_t t0 = usvt::runtime::monotonic_ns();
  for (std::uint64_t i = 1; i <= count; ++i) {
    image.header.seq = next_index++;
    mode_of(image) = i == count ? kStreamLast : kStream;
    if (!e.writer.write(image).is_ok()) return fail(name + ": stream write failed");
  }
  Owned<usvt_msg_CameraImage> answer;
  if (!await_index(e, image.header.seq, std::chrono::seconds(30), answer))
    return fail(name + ": no stream answer within 30 s");
  const double seconds = static_cast<double>(usvt::runtime::monotonic_ns() - t0) * 1e-9;
  const double received = static_cast<double>(received_of(answer.get()));
  const double bytes = static_cast<double>(image.data._length);
  std::printf(
      "stream   %-10s %9.0f B  sent %6llu  received %6.0f  %8.1f frames/s  %8.1f MB/s  udp/sample %6.1f\n",
      name.c_str(), bytes, static_cast<unsigned long long>(count), received, received / seconds,
      received * bytes / seconds * 1e-6, per_sample(udp_before, udp_out_datagrams(), count));
  return true;
}

template <typename T>
bool quit(Endpoints<T>& e, const std::string& name, T sample, std::uint64_t& next_index) {
  index_of(sample) = next_index++;
  mode_of(sample) = kQuit;
  Owned<T> echo;
  if (!e.writer.write(sample).is_ok() || !await_index(e, index_of(sample), std::chrono::seconds(10), echo))
    return fail(name + ": pong did not confirm the end");
  return true;
}

template <typename T>
bool ping(const Participant& p, const std::string& name, const T& sample, int rounds, std::size_t bytes) {
  std::vector<Endpoints<T>> e;
  std::uint64_t next_index = 1;
  return open(p, name, "ping", "pong", e) && latency(e[0], name, sample, rounds, bytes, next_index) &&
         quit(e[0], name, sample, next_index);
}

bool ping_image(const Participant& p, const std::string& name, const usvt_msg_CameraImage& image, int rounds,
                std::uint64_t stream_frames) {
  std::vector<Endpoints<usvt_msg_CameraImage>> e;
  std::uint64_t next_index = 1;
  return open(p, name, "ping", "pong", e) &&
         latency(e[0], name, image, rounds, image.data._length, next_index) &&
         stream(e[0], name, image, stream_frames, next_index) && quit(e[0], name, image, next_index);
}

bool wants(const std::string& list, const std::string& name) {
  return ("," + list + ",").find("," + name + ",") != std::string::npos;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config;
  std::string payloads = "small,radar5000,jpeg1080p,bgr1080p";
  dds_domainid_t domain = 40;
  int rounds = 2000;
  bool is_pong = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc)
      config = argv[++i];
    else if (a == "--domain" && i + 1 < argc)
      domain = static_cast<dds_domainid_t>(std::atoi(argv[++i]));
    else if (a == "--rounds" && i + 1 < argc)
      rounds = std::atoi(argv[++i]);
    else if (a == "--payloads" && i + 1 < argc)
      payloads = argv[++i];
    else if (a == "--pong")
      is_pong = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--config FILE] [--domain N] [--rounds N] "
                   "[--payloads small,radar5000,jpeg1080p,bgr1080p]\n",
                   argv[0]);
      return 2;
    }
  }
  const int scan_rounds = std::max(100, rounds / 4);
  const int jpeg_rounds = std::max(50, rounds / 10);
  const int bgr_rounds = std::max(50, rounds / 20);
  const std::uint64_t jpeg_stream = static_cast<std::uint64_t>(std::max(100, rounds / 4));
  const std::uint64_t bgr_stream = static_cast<std::uint64_t>(std::max(50, rounds / 10));
  if (is_pong) {
    auto p = Participant::create({domain, config});
    if (!p) return 1;
    int rc = 0;
    if (rc == 0 && wants(payloads, "small")) rc = pong<usvt_msg_EndOfSequence>(*p, "small");
    if (rc == 0 && wants(payloads, "radar5000")) rc = pong<usvt_msg_RadarScan>(*p, "radar5000");
    if (rc == 0 && wants(payloads, "jpeg1080p")) rc = pong<usvt_msg_CameraImage>(*p, "jpeg1080p");
    if (rc == 0 && wants(payloads, "bgr1080p")) rc = pong<usvt_msg_CameraImage>(*p, "bgr1080p");
    if (rc != 0) std::fprintf(stderr, "usvt-bench-dds-hop pong: failed with code %d\n", rc);
    return rc;
  }
  const pid_t child = ::fork();
  if (child == 0) {
    std::vector<std::string> args = {
        argv[0],      "--pong", "--domain", std::to_string(domain), "--rounds", std::to_string(rounds),
        "--payloads", payloads};
    if (!config.empty()) {
      args.push_back("--config");
      args.push_back(config);
    }
    std::vector<char*> cargs;
    for (auto& s : args)
      cargs.push_back(s.data());
    cargs.push_back(nullptr);
    ::execv("/proc/self/exe", cargs.data());
    ::_exit(127);
  }
  auto p = Participant::create({domain, config});
  if (!p) {
    std::fprintf(stderr, "%s\n", p.status().to_string().c_str());
    return 1;
  }
  bool ok = true;
  if (ok && wants(payloads, "small")) {
    usvt_msg_EndOfSequence small{};
    usvt::dds::copy_string(small.sequence_name, "bench");
    ok = ping(*p, "small", small, rounds, sizeof(small));
  }
  if (ok && wants(payloads, "radar5000")) {
    usvt::RadarScan scan;
    scan.sequence = "bench";
    scan.points.resize(5000);
    for (std::size_t i = 0; i < scan.points.size(); ++i)
      scan.points[i].range_m = static_cast<float>(i);
    usvt::dds::RadarScanMessage scan_msg;
    usvt::dds::to_message(scan, {1, 0}, scan_msg);
    ok = ping(*p, "radar5000", scan_msg.msg, scan_rounds, 5000 * sizeof(usvt_msg_RadarPoint));
  }
  const auto image_phases = [&](const char* name, usvt::ImageEncoding encoding, std::size_t bytes,
                                int latency_rounds, std::uint64_t stream_frames) {
    usvt::CameraFrame frame;
    frame.sequence = "bench";
    frame.encoding = encoding;
    frame.width_px = kImageWidthPx;
    frame.height_px = kImageHeightPx;
    frame.data.assign(bytes, 0x5a);
    usvt_msg_CameraImage image_msg;
    usvt::dds::to_message(frame, {1, 0}, image_msg);  // points into frame.data
    return ping_image(*p, name, image_msg, latency_rounds, stream_frames);
  };
  if (ok && wants(payloads, "jpeg1080p"))
    ok = image_phases("jpeg1080p", usvt::ImageEncoding::kJpeg, kJpegBytes, jpeg_rounds, jpeg_stream);
  if (ok && wants(payloads, "bgr1080p"))
    ok = image_phases("bgr1080p", usvt::ImageEncoding::kBgr8, kBgrBytes, bgr_rounds, bgr_stream);
  int status = 0;
  ::waitpid(child, &status, 0);
  return ok && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}
