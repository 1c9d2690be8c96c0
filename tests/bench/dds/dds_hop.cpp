// DDS hop benchmark: one-way publish->receive latency between two processes (round trip / 2, as ddsperf
// reports it) for a small sample, a 5,000-point radar scan and a 400 kB JPEG-sized image.
//   usvt-bench-dds-hop [--config FILE] [--domain N] [--rounds N]      (forks its own pong process)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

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

template <typename T>
struct Pair {
  Topic<T> ping_topic, pong_topic;
};

template <typename T>
bool take_one(Reader<T>& reader, WaitSet& ws, Owned<T>& out) {
  std::vector<Owned<T>> samples;
  while (samples.empty()) {
    auto woke = ws.wait(std::chrono::seconds(10));
    if (!woke || woke->empty()) return false;
    if (!reader.take(samples, 1)) return false;
  }
  out = std::move(samples[0]);
  return true;
}

// Echoes `rounds` samples from <name>/ping back to <name>/pong.
template <typename T>
int pong(const Participant& p, const std::string& name, int rounds) {
  auto in_topic = Topic<T>::create(p, "bench/" + name + "/ping");
  auto out_topic = Topic<T>::create(p, "bench/" + name + "/pong");
  if (!in_topic || !out_topic) return 1;
  auto reader = Reader<T>::create(p, *in_topic, QosProfile::kReliable, 16);
  auto writer = Writer<T>::create(p, *out_topic, QosProfile::kReliable, 16);
  auto ws = WaitSet::create(p);
  if (!reader || !writer || !ws || !ws->attach_reader(reader->handle(), 1).is_ok()) return 2;
  for (int i = 0; i < rounds; ++i) {
    Owned<T> sample;
    if (!take_one(*reader, *ws, sample)) return 3;
    if (!writer->write(sample.get()).is_ok()) return 4;
  }
  (void)dds_wait_for_acks(writer->handle(), DDS_SECS(10));
  return 0;
}

template <typename T>
bool ping(const Participant& p, const std::string& name, const T& sample, int rounds, std::size_t bytes) {
  auto out_topic = Topic<T>::create(p, "bench/" + name + "/ping");
  auto in_topic = Topic<T>::create(p, "bench/" + name + "/pong");
  if (!in_topic || !out_topic) return false;
  auto writer = Writer<T>::create(p, *out_topic, QosProfile::kReliable, 16);
  auto reader = Reader<T>::create(p, *in_topic, QosProfile::kReliable, 16);
  auto ws = WaitSet::create(p);
  if (!reader || !writer || !ws || !ws->attach_reader(reader->handle(), 1).is_ok()) return false;
  if (!writer->wait_for_readers(1, std::chrono::seconds(20)).is_ok()) return false;
  if (!reader->wait_for_writers(1, std::chrono::seconds(20)).is_ok()) return false;
  std::vector<double> one_way_us;
  const int warmup = std::max(10, rounds / 20);
  for (int i = 0; i < rounds + warmup; ++i) {
    const std::int64_t t0 = usvt::runtime::monotonic_ns();
    if (!writer->write(sample).is_ok()) return false;
    Owned<T> echo;
    if (!take_one(*reader, *ws, echo)) return false;
    const std::int64_t t1 = usvt::runtime::monotonic_ns();
    if (i >= warmup) one_way_us.push_back(static_cast<double>(t1 - t0) * 1e-3 / 2.0);
  }
  std::sort(one_way_us.begin(), one_way_us.end());
  const auto at = [&](double q) { return one_way_us[static_cast<std::size_t>(q * (one_way_us.size() - 1))]; };
  std::printf("%-12s %10zu B  rounds %5zu  one-way median %9.1f us  p99 %9.1f us\n", name.c_str(), bytes,
              one_way_us.size(), at(0.5), at(0.99));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config;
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
    else if (a == "--pong")
      is_pong = true;
    else {
      std::fprintf(stderr, "usage: %s [--config FILE] [--domain N] [--rounds N]\n", argv[0]);
      return 2;
    }
  }
  const int image_rounds = std::max(50, rounds / 10);
  const int scan_rounds = std::max(100, rounds / 4);
  if (is_pong) {
    auto p = Participant::create({domain, config});
    if (!p) return 1;
    int rc = pong<usvt_msg_EndOfSequence>(*p, "small", rounds + std::max(10, rounds / 20));
    if (rc == 0) rc = pong<usvt_msg_RadarScan>(*p, "radar5000", scan_rounds + std::max(10, scan_rounds / 20));
    if (rc == 0)
      rc = pong<usvt_msg_CameraImage>(*p, "image400k", image_rounds + std::max(10, image_rounds / 20));
    return rc;
  }
  const pid_t child = ::fork();
  if (child == 0) {
    std::vector<std::string> args = {
        argv[0], "--pong", "--domain", std::to_string(domain), "--rounds", std::to_string(rounds)};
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
  usvt_msg_EndOfSequence small{};
  usvt::dds::copy_string(small.sequence_name, "bench");
  ok = ok && ping(*p, "small", small, rounds, sizeof(small));
  usvt::RadarScan scan;
  scan.sequence = "bench";
  scan.points.resize(5000);
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    scan.points[i].range_m = static_cast<float>(i);
  usvt::dds::RadarScanMessage scan_msg;
  usvt::dds::to_message(scan, {1, 0}, scan_msg);
  ok = ok && ping(*p, "radar5000", scan_msg.msg, scan_rounds, 5000 * sizeof(usvt_msg_RadarPoint));
  usvt::CameraFrame frame;
  frame.sequence = "bench";
  frame.data.assign(400 * 1024, 0x5a);
  usvt_msg_CameraImage image_msg;
  usvt::dds::to_message(frame, {1, 0}, image_msg);
  ok = ok && ping(*p, "image400k", image_msg, image_rounds, frame.data.size());
  int status = 0;
  ::waitpid(child, &status, 0);
  return ok && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}
