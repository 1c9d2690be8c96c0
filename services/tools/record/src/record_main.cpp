// usvt-record: record DDS topics into MCAP (raw CDR, any type), and inspect or recover recordings.
//   usvt-record [--all | --topics a,b | --regex RE] --out FILE [--split-size MB] [--split-duration S]
//               [--domain N] [--dds-config FILE] [--compression none|zstd|lz4] [--chunk-seconds S]
//   usvt-record info FILE
//   usvt-record recover FILE [--out FILE]
//   usvt-record foxglove IN OUT [--domain N] [--dds-config FILE]
#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <string>

#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/mcap/reader.hpp"
#include "usvt/record/foxglove_convert.hpp"
#include "usvt/record/recorder.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/runtime/service.hpp"

namespace {

double seconds(std::uint64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

int run_info(const std::string& path) {
  const auto info = usvt::mcap::inspect(path);
  if (!info) {
    std::fprintf(stderr, "usvt-record info: %s\n", info.status().to_string().c_str());
    return usvt::runtime::kExitFailure;
  }
  const double duration = info->messages > 0 ? seconds(info->end_time - info->start_time) : 0.0;
  std::printf("file:      %s (%llu bytes, %s)\n", info->path.c_str(),
              static_cast<unsigned long long>(info->file_size),
              info->indexed ? "indexed" : "NO SUMMARY: run `usvt-record recover`");
  std::printf("messages:  %llu in %llu chunks\n", static_cast<unsigned long long>(info->messages),
              static_cast<unsigned long long>(info->chunks));
  std::printf("start:     %.9f s\nend:       %.9f s\nduration:  %.3f s\n", seconds(info->start_time),
              seconds(info->end_time), duration);
  for (const auto& m : info->metadata) {
    std::printf("metadata:  %s", m.name.c_str());
    for (const auto& [k, v] : m.entries)
      std::printf(" %s=%s", k.c_str(), v.c_str());
    std::printf("\n");
  }
  std::printf("%-36s %-32s %10s %12s %10s\n", "topic", "type", "messages", "bytes", "rate_hz");
  for (const auto& t : info->topics) {
    const double span = seconds(t.last_log_time - t.first_log_time);
    const double rate = (t.messages > 1 && span > 0.0) ? static_cast<double>(t.messages - 1) / span : 0.0;
    std::printf("%-36s %-32s %10llu %12llu %10.2f\n", t.topic.c_str(),
                t.schema_name.empty() ? "(no schema)" : t.schema_name.c_str(),
                static_cast<unsigned long long>(t.messages), static_cast<unsigned long long>(t.bytes), rate);
  }
  for (const auto& issue : info->report.issues)
    std::printf("damage:    %s\n", issue.to_string().c_str());
  return info->report.issues.empty() ? 0 : 3;
}

int run_recover(const std::string& path, std::string out) {
  const bool in_place = out.empty();
  if (in_place) out = path + ".recovering";
  const auto result = usvt::mcap::recover(path, out);
  if (!result) {
    std::fprintf(stderr, "usvt-record recover: %s\n", result.status().to_string().c_str());
    return usvt::runtime::kExitFailure;
  }
  for (const auto& issue : result->read.issues)
    std::printf("damage:    %s\n", issue.to_string().c_str());
  if (in_place) {
    const std::string kept = path + ".damaged";
    if (std::rename(path.c_str(), kept.c_str()) != 0 || std::rename(out.c_str(), path.c_str()) != 0) {
      std::fprintf(stderr, "usvt-record recover: cannot replace %s (recovered copy left in %s)\n",
                   path.c_str(), out.c_str());
      return usvt::runtime::kExitFailure;
    }
    std::printf("original kept as %s\n", kept.c_str());
    out = path;
  }
  std::printf(
      "recovered %llu messages on %llu channels into %s (%llu chunks read, %llu skipped, %llu bytes "
      "skipped%s)\n",
      static_cast<unsigned long long>(result->messages), static_cast<unsigned long long>(result->channels),
      out.c_str(), static_cast<unsigned long long>(result->read.chunks_read),
      static_cast<unsigned long long>(result->read.chunks_skipped),
      static_cast<unsigned long long>(result->read.bytes_skipped),
      result->read.truncated ? ", input was truncated" : "");
  return 0;
}

int run_foxglove(usvt::record::FoxgloveConvertOptions options) {
  const auto stats = usvt::record::convert_to_foxglove(options);
  if (!stats) {
    std::fprintf(stderr, "usvt-record foxglove: %s\n", stats.status().to_string().c_str());
    return usvt::runtime::kExitFailure;
  }
  std::printf(
      "copied %llu messages into %s and added %llu on the Foxglove channels (%llu samples not converted, "
      "%llu earlier Foxglove messages made anew)\n",
      static_cast<unsigned long long>(stats->messages), options.output.c_str(),
      static_cast<unsigned long long>(stats->foxglove_messages),
      static_cast<unsigned long long>(stats->rejected), static_cast<unsigned long long>(stats->replaced));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-record")) return 0;
  CLI::App app{"usvt-record: record DDS topics into MCAP, inspect and recover recordings"};
  app.require_subcommand(0, 1);
  usvt::record::RecorderOptions options;
  std::string compression = "none";
  std::string stored_cdr = "xcdr1";
  double split_mb = 0.0;
  int domain = -1;
  std::string level = "info";
  app.add_flag("--all", options.all, "record every topic");
  app.add_option("--topics", options.topics, "topics to record")->delimiter(',');
  app.add_option("--regex", options.regex, "record topics whose whole name matches this regex");
  app.add_option("--out", options.output, "output MCAP file");
  app.add_option("--split-size", split_mb, "start a new numbered file past this size [MB]");
  app.add_option("--split-duration", options.writer.split_duration_s,
                 "start a new numbered file every S seconds");
  app.add_option("--chunk-seconds", options.writer.chunk_max_duration_s,
                 "close and fsync a chunk at least this often [s]");
  app.add_option("--compression", compression, "chunk compression: none, zstd, lz4");
  app.add_option("--queue", options.queue_depth, "reader history depth per topic [samples]");
  app.add_flag(
      "--counted", options.counted,
      "count as a reader in the stages' waits for readers (lockstep: every sample recorded; add one to "
      "each stage's reader count); without it the recorder is an observer the stages do not wait for");
  app.add_option("--cdr", stored_cdr,
                 "xcdr1: store XCDR2 samples as XCDR1, which Foxglove decodes (usvt-play restores them); "
                 "wire: as received")
      ->check(CLI::IsMember({"xcdr1", "wire"}));
  app.add_flag("--foxglove", options.foxglove,
               "also write Foxglove channels: camera, detections, tracks, projected radar, radar cloud, "
               "bird's-eye clusters and tracks, radar-camera transform (docs/foxglove.md)");
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--dds-config", options.dds_config, "Cyclone DDS configuration file");
  app.add_option("--log-level", level, "trace, debug, info, warn, error");

  std::string file;
  std::string recover_out;
  auto* info = app.add_subcommand("info", "duration, start/end, per-topic type, count, rate, bytes");
  info->add_option("file", file, "MCAP file")->required();
  auto* recover =
      app.add_subcommand("recover", "rewrite a damaged or truncated recording with a fresh index");
  recover->add_option("file", file, "MCAP file")->required();
  recover->add_option("--out", recover_out, "write here instead of replacing FILE (kept as FILE.damaged)");
  usvt::record::FoxgloveConvertOptions convert;
  auto* foxglove =
      app.add_subcommand("foxglove", "copy a recording and add the Foxglove channels (docs/foxglove.md)");
  foxglove->fallthrough();  // --domain and --dds-config may follow the file names
  foxglove->add_option("in", convert.input, "MCAP file")->required();
  foxglove->add_option("out", convert.output, "MCAP file to write")->required();
  CLI11_PARSE(app, argc, argv);

  usvt::log::init("usvt-record", level);
  if (info->parsed()) return run_info(file);
  if (recover->parsed()) return run_recover(file, recover_out);
  if (foxglove->parsed()) {
    if (domain >= 0) convert.domain = static_cast<dds_domainid_t>(domain);
    convert.dds_config = options.dds_config;
    convert.writer.library = std::string("usvt-record ") + USVT_RECORD_VERSION;
    return run_foxglove(convert);
  }

  if (options.output.empty()) {
    std::fprintf(stderr, "usvt-record: --out FILE is required\n");
    return usvt::runtime::kExitUsage;
  }
  const auto parsed = usvt::mcap::parse_compression(compression);
  if (!parsed) {
    std::fprintf(stderr, "usvt-record: %s\n", parsed.status().to_string().c_str());
    return usvt::runtime::kExitUsage;
  }
  options.writer.compression = *parsed;
  options.stored_cdr =
      stored_cdr == "wire" ? usvt::record::StoredCdr::kWire : usvt::record::StoredCdr::kXcdr1;
  options.writer.library = std::string("usvt-record ") + USVT_RECORD_VERSION;
  options.writer.split_size_bytes = static_cast<std::uint64_t>(split_mb * 1024.0 * 1024.0);
  if (domain >= 0) options.domain = static_cast<dds_domainid_t>(domain);
  for (int i = 0; i < argc; ++i)
    options.command_line += (i ? " " : "") + std::string(argv[i]);

  usvt::runtime::Service service("usvt-record");
  std::atomic<bool> stop{false};
  const auto on_stop = service.on_stop([&] { stop.store(true, std::memory_order_release); });
  const auto stats = usvt::record::record(options, stop);
  if (!stats) {
    usvt::log::get().error("{}", stats.status().to_string());
    return usvt::runtime::kExitFailure;
  }
  std::printf("recorded %llu messages, %llu bytes, %llu chunks in %.1f s into",
              static_cast<unsigned long long>(stats->messages), static_cast<unsigned long long>(stats->bytes),
              static_cast<unsigned long long>(stats->chunks), stats->duration_s);
  for (const auto& f : stats->files)
    std::printf(" %s", f.c_str());
  std::printf("\n");
  if (options.foxglove) {
    std::printf("  Foxglove channels: %llu messages, %llu samples not converted\n",
                static_cast<unsigned long long>(stats->foxglove_messages),
                static_cast<unsigned long long>(stats->foxglove_rejected));
  }
  for (const auto& t : stats->topics) {
    std::printf("  %-36s %-32s %10llu msgs %12llu bytes %6llu lost%s\n", t.topic.c_str(), t.type_name.c_str(),
                static_cast<unsigned long long>(t.messages), static_cast<unsigned long long>(t.bytes),
                static_cast<unsigned long long>(t.lost), t.has_schema ? "" : " (no schema)");
    if (t.kept_wire > 0) {
      std::printf("  %-36s %llu of them stored as received, not as XCDR1: %s\n", "",
                  static_cast<unsigned long long>(t.kept_wire), t.why_kept.c_str());
    }
  }
  return 0;
}
