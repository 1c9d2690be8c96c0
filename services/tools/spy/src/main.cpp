// usvt-spy: look at the DDS bus from the command line. Lists topics and processes, prints samples of any
// topic as JSON (types are discovered at run time, nothing is compiled in), measures rates, bandwidth and
// delays, prints a topic's IDL, and shows a live table of the stages' health.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include "usvt/bus/cdr.hpp"
#include "usvt/bus/discovery.hpp"
#include "usvt/bus/reader.hpp"
#include "usvt/bus/types.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/dds/types.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

constexpr dds_duration_t kPollPeriod = DDS_MSECS(100);  // how often a wait looks at the stop flag

struct Options {
  int domain = -1;
  std::string dds_config;
  std::string log_level = "warn";
  int timeout_ms = 5000;  // topic discovery, type lookup and (echo --once/--count) the first sample, in all
  dds_time_t deadline = DDS_NEVER;  // start + timeout_ms
  int wait_ms = 1500;               // discovery window of ls / ps / health --once
  double duration_s = 0;            // live commands: stop after this long (0: until Ctrl-C)
  double period_s = 1.0;            // live commands: report period
  // echo
  std::string topic;
  bool once = false;
  std::size_t count = 0;
  std::string field;
  bool full = false;
  std::size_t max_elements = 32;
  bool with_info = false;
};

dds_duration_t ms(int value) {
  return DDS_MSECS(static_cast<std::int64_t>(value));
}

// What is left until `deadline` (0 once passed).
dds_duration_t left(dds_time_t deadline) {
  const dds_time_t now = dds_time();
  return now >= deadline ? 0 : deadline - now;
}

int fail(const usvt::Status& status) {
  std::fprintf(stderr, "usvt-spy: %s\n", status.to_string().c_str());
  return usvt::runtime::kExitFailure;
}

// Stops at Ctrl-C or after --duration-s.
class Clock {
 public:
  explicit Clock(double duration_s)
      : deadline_(duration_s > 0 ? dds_time() + static_cast<dds_time_t>(duration_s * 1e9) : DDS_NEVER) {}
  [[nodiscard]] bool done() const { return g_stop.load() || dds_time() >= deadline_; }

 private:
  dds_time_t deadline_;
};

std::string pad(const std::string& text, std::size_t width) {
  return text.size() >= width ? text + " " : text + std::string(width - text.size(), ' ');
}

void print_table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows)
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (widths.size() <= i) widths.push_back(0);
      widths[i] = std::max(widths[i], row[i].size() + 2);
    }
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i)
      line += i + 1 < row.size() ? pad(row[i], widths[i]) : row[i];
    std::cout << line << "\n";
  }
  std::cout.flush();
}

std::string join_qos(const std::vector<usvt::bus::QosSummary>& list) {
  std::string text;
  for (const auto& qos : list)
    text += (text.empty() ? "" : " | ") + usvt::bus::to_string(qos);
  return text.empty() ? "-" : text;
}

int run_ls(dds_entity_t participant, const Options& options) {
  auto discovery = usvt::bus::Discovery::create(participant);
  if (!discovery) return fail(discovery.status());
  if (auto status = discovery->collect(ms(options.wait_ms)); !status) return fail(status);
  std::vector<std::vector<std::string>> rows{{"TOPIC", "TYPE", "PUB", "SUB", "WRITER QOS", "READER QOS"}};
  for (const auto& topic : discovery->topics()) {
    std::string types;
    for (const auto& name : topic.type_names)
      types += (types.empty() ? "" : ",") + name;
    rows.push_back({topic.name, types, std::to_string(topic.writers), std::to_string(topic.readers),
                    join_qos(topic.writer_qos), join_qos(topic.reader_qos)});
  }
  print_table(rows);
  return 0;
}

int run_ps(dds_entity_t participant, const Options& options) {
  auto discovery = usvt::bus::Discovery::create(participant);
  if (!discovery) return fail(discovery.status());
  if (auto status = discovery->collect(ms(options.wait_ms)); !status) return fail(status);
  std::map<std::string, std::pair<std::set<std::string>, std::set<std::string>>> topics;  // guid -> pub, sub
  for (const auto& entry : discovery->endpoints()) {
    auto& sets = topics[entry.second.participant_guid];
    (entry.second.is_writer ? sets.first : sets.second).insert(entry.second.topic);
  }
  std::vector<const usvt::bus::ParticipantInfo*> sorted;
  for (const auto& entry : discovery->participants())
    sorted.push_back(&entry.second);
  std::sort(sorted.begin(), sorted.end(), [](const auto* a, const auto* b) {
    return std::tie(a->host, a->process_name, a->pid) < std::tie(b->host, b->process_name, b->pid);
  });
  std::vector<std::vector<std::string>> rows{{"HOST", "PID", "PROCESS", "PUBLISHES", "SUBSCRIBES", "GUID"}};
  auto list = [](const std::set<std::string>& names) {
    std::string text;
    for (const auto& name : names)
      text += (text.empty() ? "" : ",") + name;
    return text.empty() ? std::string("-") : text;
  };
  for (const auto* p : sorted) {
    const auto& sets = topics[p->guid];
    rows.push_back({p->host.empty() ? "?" : p->host, p->pid < 0 ? "?" : std::to_string(p->pid),
                    p->process_name.empty() ? "?" : p->process_name, list(sets.first), list(sets.second),
                    p->guid});
  }
  print_table(rows);
  return 0;
}

// The usvt message types this binary has compiled in: a fallback when Cyclone cannot build a topic from a
// discovered type. Samples are decoded with the discovered type either way.
const dds_topic_descriptor_t* compiled_type(const std::string& type_name) {
  static const dds_topic_descriptor_t* const known[] = {
      &usvt_msg_CameraImage_desc,     &usvt_msg_RadarScan_desc,     &usvt_msg_GpsFix_desc,
      &usvt_msg_ImuSample_desc,       &usvt_msg_Calibration_desc,   &usvt_msg_SyncedFrame_desc,
      &usvt_msg_Detections2D_desc,    &usvt_msg_RadarClusters_desc, &usvt_msg_TrackList_desc,
      &usvt_msg_TrackerSnapshot_desc, &usvt_msg_StageHealth_desc,   &usvt_msg_EndOfSequence_desc,
      &usvt_msg_ReplayControl_desc,   &usvt_msg_SequenceInfo_desc};
  for (const dds_topic_descriptor_t* descriptor : known)
    if (type_name == descriptor->m_typename) return descriptor;
  return nullptr;
}

usvt::Expected<usvt::bus::RawReader> open_reader(dds_entity_t participant, const Options& options) {
  usvt::bus::RawReaderOptions reader_options;
  reader_options.discovery_timeout = ms(options.timeout_ms);
  reader_options.type_timeout = ms(options.timeout_ms);
  reader_options.deadline = options.deadline;
  reader_options.compiled_type = compiled_type;
  reader_options.observer = true;  // never counted by a stage waiting for its readers
  return usvt::bus::RawReader::create(participant, options.topic, reader_options);
}

int run_typeof(dds_entity_t participant, const Options& options) {
  auto discovery = usvt::bus::Discovery::create(participant);
  if (!discovery) return fail(discovery.status());
  auto endpoint = discovery->wait_for_topic(options.topic, left(options.deadline));
  if (!endpoint) return fail(endpoint.status());
  auto type = usvt::bus::resolve_type(participant, endpoint->type_info.get(), left(options.deadline));
  if (!type) return fail(type.status());
  std::cout << "// topic " << options.topic << ", type " << endpoint->type_name << "\n"
            << usvt::bus::idl_text(**type);
  std::cout.flush();
  return 0;
}

// Calls `handle` for every sample until it returns false, Ctrl-C or --duration-s; `tick` every period. With
// `first_by`, fails (exit 1) if no sample has come by then.
template <typename Handle, typename Tick>
int for_each_sample(usvt::bus::RawReader& reader, const Options& options, Handle handle, Tick tick,
                    dds_time_t first_by = DDS_NEVER) {
  const Clock clock(options.duration_s);
  const auto period = static_cast<dds_time_t>(options.period_s * 1e9);
  dds_time_t next_tick = dds_time() + period;
  std::vector<usvt::bus::RawSample> samples;
  bool any = false;
  while (!clock.done()) {
    auto ready = reader.wait(any ? kPollPeriod
                                 : std::min(kPollPeriod, std::max<dds_duration_t>(0, first_by - dds_time())));
    if (!ready) return fail(ready.status());
    samples.clear();
    auto taken = reader.take(samples);
    if (!taken) return fail(taken.status());
    any = any || !samples.empty();
    for (const auto& sample : samples)
      if (!handle(sample)) return 0;
    if (!any && dds_time() >= first_by) {
      const auto matched = reader.matched_writers();
      std::fprintf(stderr, "usvt-spy: timeout: no sample of '%s' within %d ms (%u writers matched)\n",
                   options.topic.c_str(), options.timeout_ms, matched ? *matched : 0U);
      return usvt::runtime::kExitFailure;
    }
    if (dds_time() >= next_tick) {
      tick();
      next_tick += period;
    }
  }
  return 0;
}

int run_echo(dds_entity_t participant, const Options& options) {
  auto reader = open_reader(participant, options);
  if (!reader) return fail(reader.status());
  usvt::bus::DecodeOptions decode;
  decode.max_elements = options.full ? 0 : options.max_elements;
  const std::size_t limit = options.once ? 1 : options.count;
  std::size_t printed = 0;
  int rc = 0;
  const int loop_rc = for_each_sample(
      *reader, options,
      [&](const usvt::bus::RawSample& sample) {
        if (!sample.valid_data) return true;
        auto value = usvt::bus::decode_cdr(sample.bytes.data(), sample.bytes.size(), *reader->type(), decode);
        if (!value) {
          std::fprintf(stderr, "usvt-spy: %s: %s\n", options.topic.c_str(),
                       value.status().to_string().c_str());
          rc = 1;
          return true;
        }
        const usvt::bus::Value* shown = &*value;
        if (!options.field.empty()) {
          shown = value->find(options.field);
          if (shown == nullptr) {
            std::fprintf(stderr, "usvt-spy: %s: no field '%s' in %s\n", options.topic.c_str(),
                         options.field.c_str(), reader->type_name().c_str());
            rc = 1;
            return false;
          }
        }
        if (options.with_info)
          std::cout << "{\"source_timestamp_ns\":" << sample.source_timestamp_ns
                    << ",\"bytes\":" << sample.bytes.size() << ",\"sample\":" << usvt::bus::to_json(*shown)
                    << "}\n";
        else
          std::cout << usvt::bus::to_json(*shown) << "\n";
        std::cout.flush();
        ++printed;
        return limit == 0 || printed < limit;
      },
      [] {},
      // A bounded request (--once, --count) gives up at the deadline; a plain echo runs until Ctrl-C.
      limit > 0 ? options.deadline : DDS_NEVER);
  return loop_rc != 0 ? loop_rc : rc;
}

struct IntervalStats {
  std::vector<double> intervals_s;
  dds_time_t last = 0;
  void add(dds_time_t t) {
    if (last != 0) intervals_s.push_back(static_cast<double>(t - last) * 1e-9);
    last = t;
  }
};

int run_hz(dds_entity_t participant, const Options& options) {
  auto reader = open_reader(participant, options);
  if (!reader) return fail(reader.status());
  IntervalStats stats;
  return for_each_sample(
      *reader, options,
      [&](const usvt::bus::RawSample& sample) {
        if (sample.valid_data) stats.add(sample.reception_ns);
        return true;
      },
      [&] {
        const auto& v = stats.intervals_s;
        if (v.empty()) {
          std::printf("%s: no new samples\n", options.topic.c_str());
        } else {
          double sum = 0, sq = 0;
          for (double x : v)
            sum += x;
          const double mean = sum / static_cast<double>(v.size());
          for (double x : v)
            sq += (x - mean) * (x - mean);
          const double std_dev = std::sqrt(sq / static_cast<double>(v.size()));
          std::printf("%s: rate %.2f Hz  min %.3f ms  max %.3f ms  std %.3f ms  window %zu\n",
                      options.topic.c_str(), 1.0 / mean, *std::min_element(v.begin(), v.end()) * 1e3,
                      *std::max_element(v.begin(), v.end()) * 1e3, std_dev * 1e3, v.size());
        }
        std::fflush(stdout);
        stats.intervals_s.clear();
      });
}

int run_bw(dds_entity_t participant, const Options& options) {
  auto reader = open_reader(participant, options);
  if (!reader) return fail(reader.status());
  std::size_t bytes = 0, count = 0, largest = 0;
  dds_time_t since = dds_time();
  return for_each_sample(
      *reader, options,
      [&](const usvt::bus::RawSample& sample) {
        bytes += sample.bytes.size();
        largest = std::max(largest, sample.bytes.size());
        ++count;
        return true;
      },
      [&] {
        const dds_time_t now = dds_time();
        const double seconds = static_cast<double>(now - since) * 1e-9;
        std::printf("%s: %.1f kB/s  %zu samples  mean %.0f B  max %zu B\n", options.topic.c_str(),
                    static_cast<double>(bytes) / 1e3 / seconds, count,
                    count > 0 ? static_cast<double>(bytes) / static_cast<double>(count) : 0.0, largest);
        std::fflush(stdout);
        bytes = count = largest = 0;
        since = now;
      });
}

struct Spread {
  std::vector<double> values_ms;
  void print(const char* label) const {
    if (values_ms.empty()) return;
    double sum = 0;
    for (double x : values_ms)
      sum += x;
    std::printf("  %s mean %.3f ms  min %.3f ms  max %.3f ms", label,
                sum / static_cast<double>(values_ms.size()),
                *std::min_element(values_ms.begin(), values_ms.end()),
                *std::max_element(values_ms.begin(), values_ms.end()));
  }
};

// "stamp_ns" or "<member>.stamp_ns" (e.g. header.stamp_ns); empty if the type has neither.
std::string find_stamp(const usvt::bus::Type& top) {
  const usvt::bus::Type& type = usvt::bus::strip_alias(top);
  for (const auto& member : type.members)
    if (member.name == "stamp_ns") return member.name;
  for (const auto& member : type.members) {
    const usvt::bus::Type& inner = usvt::bus::strip_alias(*member.type);
    for (const auto& nested : inner.members)
      if (nested.name == "stamp_ns") return member.name + ".stamp_ns";
  }
  return {};
}

int run_delay(dds_entity_t participant, const Options& options) {
  auto reader = open_reader(participant, options);
  if (!reader) return fail(reader.status());
  const std::string stamp_path = find_stamp(*reader->type());
  const bool has_stamp = !stamp_path.empty();
  usvt::bus::DecodeOptions decode;
  decode.max_elements = 1;  // only the stamp is needed
  Spread transport, stamp;
  return for_each_sample(
      *reader, options,
      [&](const usvt::bus::RawSample& sample) {
        if (!sample.valid_data) return true;
        transport.values_ms.push_back(static_cast<double>(sample.reception_ns - sample.source_timestamp_ns) *
                                      1e-6);
        if (has_stamp) {
          auto value =
              usvt::bus::decode_cdr(sample.bytes.data(), sample.bytes.size(), *reader->type(), decode);
          const usvt::bus::Value* field = value ? value->find(stamp_path) : nullptr;
          if (field != nullptr && field->as_double())
            stamp.values_ms.push_back((static_cast<double>(sample.reception_ns) - *field->as_double()) *
                                      1e-6);
        }
        return true;
      },
      [&] {
        if (transport.values_ms.empty()) {
          std::printf("%s: no new samples\n", options.topic.c_str());
        } else {
          std::printf("%s: %zu samples ", options.topic.c_str(), transport.values_ms.size());
          transport.print("now-source_timestamp");
          stamp.print(("now-" + stamp_path).c_str());
          std::printf("\n");
        }
        std::fflush(stdout);
        transport.values_ms.clear();
        stamp.values_ms.clear();
      });
}

std::string text_of(const usvt::bus::Value& sample, const std::string& field, int decimals = -1) {
  const usvt::bus::Value* value = sample.find(field);
  if (value == nullptr) return "-";
  if (decimals >= 0 && value->as_double()) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.*f", decimals, *value->as_double());
    return text;
  }
  if (value->kind == usvt::bus::Value::Kind::kString) return value->text;
  return usvt::bus::to_json(*value);
}

double number_of(const usvt::bus::Value& sample, const std::string& field) {
  const usvt::bus::Value* value = sample.find(field);
  return value == nullptr ? 0.0 : value->as_double().value_or(0.0);
}

// One row per input topic of every stage: received samples, gaps in the writer's seq numbers (lost), samples
// that came after the stage had decided without them (late), and lost as a share of received + lost.
std::vector<std::vector<std::string>> topic_table(const std::map<std::string, usvt::bus::Value>& latest) {
  std::vector<std::vector<std::string>> rows{
      {"STAGE", "HOST", "PID", "TOPIC", "RECEIVED", "LOST", "LATE", "LOST_%"}};
  for (const auto& entry : latest) {
    const auto& s = entry.second;
    const usvt::bus::Value* topics = s.find("topics");
    if (topics == nullptr || topics->kind != usvt::bus::Value::Kind::kArray) continue;
    for (const auto& topic : topics->items) {
      const double received = number_of(topic, "received");
      const double lost = number_of(topic, "lost");
      char share[32] = "-";
      if (received + lost > 0) std::snprintf(share, sizeof(share), "%.1f", 100.0 * lost / (received + lost));
      rows.push_back({text_of(s, "stage"), text_of(s, "host"), text_of(s, "pid"), text_of(topic, "topic"),
                      text_of(topic, "received"), text_of(topic, "lost"), text_of(topic, "late"), share});
    }
  }
  return rows;
}

int run_health(dds_entity_t participant, const Options& options) {
  Options health = options;
  health.topic = usvt::dds::topics::kHealth;
  auto reader = open_reader(participant, health);
  if (!reader) return fail(reader.status());
  usvt::bus::DecodeOptions decode;
  decode.max_elements = 0;
  std::map<std::string, usvt::bus::Value> latest;  // by stage/host/pid
  const bool tty = isatty(fileno(stdout)) != 0;
  auto print = [&] {
    std::vector<std::vector<std::string>> rows{{"STAGE", "HOST", "PID", "STATE", "UPTIME_S", "PROCESSED",
                                                "DROPPED", "ERRORS", "P50_MS", "P99_MS", "MAX_MS", "STATUS"}};
    for (const auto& entry : latest) {
      const auto& s = entry.second;
      rows.push_back({text_of(s, "stage"), text_of(s, "host"), text_of(s, "pid"), text_of(s, "state"),
                      text_of(s, "uptime_s", 0), text_of(s, "processed"), text_of(s, "dropped"),
                      text_of(s, "errors"), text_of(s, "latency_p50_ms", 2), text_of(s, "latency_p99_ms", 2),
                      text_of(s, "latency_max_ms", 2), text_of(s, "status")});
    }
    const auto topic_rows = topic_table(latest);
    if (tty) std::cout << "\033[H\033[2J";
    print_table(rows);
    if (topic_rows.size() > 1) {
      std::cout << "\n";
      print_table(topic_rows);
    }
    if (!tty) std::cout << "\n";
  };
  if (options.once) {
    // The window starts once the readers of every known stage are matched (slow on a secure bus), within
    // --timeout-ms.
    auto matched = reader->wait_for_writers(reader->known_writers(), options.deadline);
    if (!matched) return fail(matched.status());
  }
  health.duration_s = options.once ? static_cast<double>(options.wait_ms) / 1e3 : options.duration_s;
  const int rc = for_each_sample(
      *reader, health,
      [&](const usvt::bus::RawSample& sample) {
        if (!sample.valid_data) return true;
        auto value = usvt::bus::decode_cdr(sample.bytes.data(), sample.bytes.size(), *reader->type(), decode);
        if (!value) {
          std::fprintf(stderr, "usvt-spy: %s: %s\n", usvt::dds::topics::kHealth,
                       value.status().to_string().c_str());
          return true;
        }
        latest[text_of(*value, "stage") + "/" + text_of(*value, "host") + "/" + text_of(*value, "pid")] =
            *value;
        return true;
      },
      [&] {
        if (!options.once) print();
      });
  print();  // the final table (live mode: at Ctrl-C or --duration-s)
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-spy")) return 0;
  CLI::App app{"usvt-spy: inspect the DDS bus (topics, processes, samples of any type, rates, health)"};
  app.require_subcommand(1);
  Options options;
  app.add_option("--domain", options.domain, "DDS domain id (default: the configuration's)");
  app.add_option("--dds-config", options.dds_config, "Cyclone DDS XML (file); default: $CYCLONEDDS_URI");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error")->capture_default_str();
  app.add_option("--timeout-ms", options.timeout_ms,
                 "wait at most this long in all for a topic, its type and (echo --once/--count) the first "
                 "sample")
      ->capture_default_str();

  auto* ls = app.add_subcommand("ls", "topics with types, publisher/subscriber counts and QoS");
  auto* ps = app.add_subcommand("ps", "processes on the bus by host, name and pid");
  for (auto* sub : {ls, ps})
    sub->add_option("--wait-ms", options.wait_ms, "discovery window")->capture_default_str();

  auto add_live = [&](CLI::App* sub) {
    sub->add_option("topic", options.topic, "topic name, e.g. usvt/radar/scan")->required();
    sub->add_option("--duration-s", options.duration_s, "stop after this long (default: Ctrl-C)");
    sub->add_option("--period-s", options.period_s, "report period")->capture_default_str();
  };
  auto* echo = app.add_subcommand("echo", "print samples as JSON lines");
  add_live(echo);
  echo->add_flag("--once", options.once, "print one sample and exit");
  echo->add_option("--count", options.count, "print N samples and exit");
  echo->add_option("--field", options.field, "print only this member (a.b.c; numbers index arrays)");
  echo->add_flag("--full", options.full, "print long sequences and arrays in full");
  echo->add_option("--max-elements", options.max_elements, "summarise sequences longer than this")
      ->capture_default_str();
  echo->add_flag("--info", options.with_info, "wrap each sample with its source timestamp and size");
  auto* hz = app.add_subcommand("hz", "sample rate with min/max/std of the intervals");
  add_live(hz);
  auto* bw = app.add_subcommand("bw", "bandwidth of a topic (serialized bytes/s)");
  add_live(bw);
  auto* delay = app.add_subcommand("delay", "now - source timestamp, and now - stamp_ns if the type has one");
  add_live(delay);
  auto* type_of = app.add_subcommand("typeof", "the IDL of a topic's type");
  type_of->add_option("topic", options.topic, "topic name")->required();
  auto* health = app.add_subcommand("health", "live table of every stage's usvt/health samples");
  health->add_flag("--once", options.once, "collect for --wait-ms, print one table and exit");
  health->add_option("--wait-ms", options.wait_ms, "collection window of --once")->capture_default_str();
  health->add_option("--duration-s", options.duration_s, "stop after this long (default: Ctrl-C)");
  health->add_option("--period-s", options.period_s, "redraw period")->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  options.deadline = dds_time() + ms(options.timeout_ms);
  usvt::log::init("usvt-spy", options.log_level);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  usvt::dds::ParticipantOptions participant_options;
  if (options.domain >= 0) participant_options.domain_id = static_cast<dds_domainid_t>(options.domain);
  participant_options.config = options.dds_config;
  auto participant = usvt::dds::Participant::create(participant_options);
  if (!participant) return fail(participant.status());
  const dds_entity_t handle = participant->handle();

  if (ls->parsed()) return run_ls(handle, options);
  if (ps->parsed()) return run_ps(handle, options);
  if (echo->parsed()) return run_echo(handle, options);
  if (hz->parsed()) return run_hz(handle, options);
  if (bw->parsed()) return run_bw(handle, options);
  if (delay->parsed()) return run_delay(handle, options);
  if (type_of->parsed()) return run_typeof(handle, options);
  if (health->parsed()) return run_health(handle, options);
  return usvt::runtime::kExitUsage;
}
