// usvt-play: play an MCAP recording back onto DDS, writing the recorded raw CDR.
//   usvt-play FILE [--rate X] [--loop] [--start-offset S] [--topics a,b | --regex RE] [--lockstep]
//             [--domain N] [--dds-config FILE]
#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <string>

#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/record/player.hpp"
#include "usvt/runtime/exit_codes.hpp"
#include "usvt/runtime/service.hpp"

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-play")) return 0;
  CLI::App app{"usvt-play: play an MCAP recording onto DDS (raw CDR, publish-time pacing)"};
  usvt::record::PlayerOptions options;
  int domain = -1;
  std::string level = "info";
  app.add_option("file", options.input, "MCAP file")->required();
  app.add_option("--rate", options.rate, "speed factor (2: twice as fast)");
  app.add_flag("--loop", options.loop, "start over at the end until stopped");
  app.add_option("--start-offset", options.start_offset_s, "skip this many seconds from the start");
  app.add_option("--topics", options.topics, "topics to play")->delimiter(',');
  app.add_option("--regex", options.regex, "play topics whose whole name matches this regex");
  app.add_flag("--lockstep", options.lockstep,
               "no pacing: each sample acknowledged by the readers before the next");
  app.add_option("--discovery", options.discovery_s, "look this long for readers and their types [s]");
  app.add_option("--wait-readers", options.wait_readers_s, "wait this long for readers to match [s]");
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--dds-config", options.dds_config, "Cyclone DDS configuration file");
  app.add_option("--log-level", level, "trace, debug, info, warn, error");
  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-play", level);
  if (domain >= 0) options.domain = static_cast<dds_domainid_t>(domain);

  usvt::runtime::Service service("usvt-play");
  std::atomic<bool> stop{false};
  usvt::record::Player player;
  const auto on_stop = service.on_stop([&] {
    stop.store(true, std::memory_order_release);
    player.wake();
  });
  const auto stats = player.play(options, stop);
  if (!stats) {
    usvt::log::get().error("{}", stats.status().to_string());
    return usvt::runtime::kExitFailure;
  }
  std::printf("played %llu messages in %.2f s (%llu pass%s)\n",
              static_cast<unsigned long long>(stats->messages), stats->duration_s,
              static_cast<unsigned long long>(stats->loops), stats->loops == 1 ? "" : "es");
  for (const auto& t : stats->topics) {
    std::printf("  %-36s %-32s %10llu msgs %6llu failed %10llu XCDR1->XCDR2  type from the %s\n",
                t.topic.c_str(), t.type_name.c_str(), static_cast<unsigned long long>(t.messages),
                static_cast<unsigned long long>(t.failed), static_cast<unsigned long long>(t.restored),
                t.type_source.c_str());
  }
  for (const auto& s : stats->skipped)
    std::printf("  skipped %s\n", s.c_str());
  return 0;
}
