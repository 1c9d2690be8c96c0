// usvt-spy against a publisher of a type the spy was not built with (domain 32): echo decodes every field,
// typeof prints IDL that idlc accepts, ls and ps list the publisher.

#include <unistd.h>
#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

constexpr int kDomain = 32;

struct Output {
  int status = -1;
  std::string text;
};

// Runs a shell command (bounded by `timeout`), returns its stdout.
Output run(const std::string& command) {
  Output out;
  FILE* pipe = popen(("timeout 60 " + command).c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr)
    out.text += buffer;
  out.status = pclose(pipe);
  return out;
}

std::string spy(const std::string& arguments) {
  return usvt::test::binary_path("services/tools/spy/usvt-spy") + " --domain " + std::to_string(kDomain) +
         " --dds-config " + usvt::test::loopback_config() + " --timeout-ms 20000 " + arguments;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

// What the publisher sends as sample i, as JSON, with stamp_ns cut off.
std::string expected_json(unsigned i) {
  const char* moods[] = {"CALM", "ROUGH", "STORMY"};
  auto number = [](double v) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.17g", v);
    return std::string(text);
  };
  std::string trail;
  for (unsigned k = 0; k < i % 4; ++k)
    trail += (k > 0 ? "," : "") + std::string("{\"x\":") + std::to_string(k) +
             ",\"y\":" + std::to_string(2 * k) + "}";
  return "{\"id\":" + std::to_string(i) + ",\"label\":\"probe-" + std::to_string(i) + "\",\"mood\":\"" +
         moods[i % 3] + "\",\"where\":{\"x\":" + number(i / 2.0) + ",\"y\":-" + std::to_string(i) +
         "},\"trail\":[" + trail + "],\"gains\":[1.5,2.5," + std::to_string(i) + "],\"codes\":[" +
         std::to_string(i) + ",-" + std::to_string(i) + "],\"flag\":" + (i % 2 == 1 ? "true" : "false") +
         ",\"stamp_ns\":";
}

}  // namespace

TEST_CASE("usvt-spy decodes, describes and lists a type it was not built with", "[spy]") {
  usvt::test::ChildProcess publisher(usvt::test::binary_path("tests/integration/spy/usvt_test_spy_publisher"),
                                     {std::to_string(kDomain), usvt::test::loopback_config()});

  SECTION("echo --count 3 prints three samples with every field value") {
    const Output out = run(spy("echo probe/reading --count 3"));
    INFO(out.text);
    REQUIRE(out.status == 0);
    const auto lines = lines_of(out.text);
    REQUIRE(lines.size() == 3);
    const std::regex id_pattern("^\\{\"id\":([0-9]+),");
    for (const std::string& line : lines) {
      std::smatch match;
      REQUIRE(std::regex_search(line, match, id_pattern));
      const auto id = static_cast<unsigned>(std::stoul(match[1]));
      const std::string expected = expected_json(id);
      CHECK(line.substr(0, expected.size()) == expected);
      CHECK(std::regex_match(line.substr(expected.size()), std::regex("[0-9]+\\}")));
    }
  }

  SECTION("echo --field picks one member") {
    const Output out = run(spy("echo probe/reading --once --field where.y"));
    INFO(out.text);
    REQUIRE(out.status == 0);
    const auto lines = lines_of(out.text);
    REQUIRE(lines.size() == 1);
    CHECK(std::regex_match(lines[0], std::regex("-[0-9]+")));
  }

  SECTION("typeof prints IDL that declares the type and compiles") {
    const Output out = run(spy("typeof probe/reading"));
    INFO(out.text);
    REQUIRE(out.status == 0);
    CHECK_THAT(out.text, Catch::Contains("enum Mood {\n      CALM,\n      ROUGH,\n      STORMY\n    };"));
    CHECK_THAT(out.text, Catch::Contains("@final struct Point {\n      double x;\n      double y;\n    };"));
    CHECK_THAT(out.text, Catch::Contains(
                             "@appendable struct Reading {\n      @key uint32 id;\n      string<16> label;\n"
                             "      probe::nested::Mood mood;\n      probe::nested::Point where;\n"
                             "      sequence<probe::nested::Point> trail;\n      float gains[3];\n"
                             "      sequence<int16> codes;\n      boolean flag;\n      int64 stamp_ns;\n"));
    const std::string idlc = USVT_IDLC;
    if (idlc.empty()) {
      WARN("idlc not found: the IDL was not compiled");
    } else {
      const std::string dir = "/tmp/usvt-spy-test-" + std::to_string(getpid());
      REQUIRE(std::system(("mkdir -p " + dir).c_str()) == 0);
      std::ofstream(dir + "/reading.idl") << out.text;
      const int rc = std::system((idlc + " -o " + dir + " " + dir + "/reading.idl").c_str());
      (void)std::system(("rm -rf " + dir).c_str());
      CHECK(rc == 0);
    }
  }

  SECTION("ls lists the topic with its type and publisher") {
    const Output out = run(spy("ls --wait-ms 1500"));
    INFO(out.text);
    REQUIRE(out.status == 0);
    CHECK(std::regex_search(out.text, std::regex("probe/reading +probe::nested::Reading +1 +0 +reliable")));
  }

  SECTION("ps shows the publisher's process and pid") {
    const Output out = run(spy("ps --wait-ms 1500"));
    INFO(out.text);
    REQUIRE(out.status == 0);
    CHECK(std::regex_search(
        out.text, std::regex(std::to_string(publisher.pid()) + " +usvt_test_spy_publisher +probe/reading")));
  }

  SECTION("an unknown topic is an error naming topic and domain") {
    const Output out =
        run(usvt::test::binary_path("services/tools/spy/usvt-spy") + " --domain " + std::to_string(kDomain) +
            " --dds-config " + usvt::test::loopback_config() + " --timeout-ms 500 echo probe/missing 2>&1");
    CHECK(out.status != 0);
    CHECK_THAT(out.text, Catch::Contains("probe/missing") && Catch::Contains("domain 32"));
  }
}

TEST_CASE("usvt-spy health shows each stage's per-topic received, lost and late counts", "[spy][health]") {
  // usvt-ingest replays a small simulated sequence to usvt-sync on domain 52; sync counts what it received
  // per input topic (seq gaps are lost), and the spy's health table shows those counters per stage and topic.
  constexpr int kHealthDomain = 52;
  constexpr int kFrames = 45;
  const std::string dir = "/tmp/usvt-spy-health-" + std::to_string(getpid());
  const std::string data = dir + "/data";
  const std::string config_dir = std::string(USVT_SOURCE_DIR) + "/deploy/config";
  const std::string bus =
      "--dds-config " + usvt::test::loopback_config() + " --domain " + std::to_string(kHealthDomain);
  const Output sim = run(usvt::test::binary_path("services/tools/sim/usvt-sim") +
                         " --preset wide_river_day_clear --frames " + std::to_string(kFrames) +
                         " --width 320 --height 180 --seed 7 --quiet --out " + data);
  REQUIRE(sim.status == 0);
  const std::string sequence = "wide_river_day_clear";
  const std::vector<std::string> bus_args{"--dds-config", usvt::test::loopback_config(),
                                          "--domain",     std::to_string(kHealthDomain),
                                          "--log-level",  "warn"};
  auto with_bus = [&](std::vector<std::string> args) {
    args.insert(args.end(), bus_args.begin(), bus_args.end());
    return args;
  };
  usvt::test::ChildProcess sync(
      usvt::test::binary_path("services/sync/usvt-sync"),
      with_bus({"--config", config_dir + "/sync.yaml", "--dataset", data, "--health-period-ms", "200"}));
  usvt::test::ChildProcess ingest(
      usvt::test::binary_path("services/ingest/usvt-ingest"),
      with_bus({"--config", config_dir + "/ingest.yaml", "--dataset", data, "--seq", sequence, "--quiet",
                "--camera-readers", "1", "--radar-readers", "1", "--nav-readers", "1", "--eos-readers", "1",
                "--wait-timeout", "30"}));
  REQUIRE(ingest.wait(60000) == 0);

  const Output out = run(usvt::test::binary_path("services/tools/spy/usvt-spy") + " " + bus +
                         " --timeout-ms 20000 health --once --wait-ms 1500");
  (void)std::system(("rm -rf " + dir).c_str());
  INFO(out.text);
  REQUIRE(out.status == 0);
  CHECK(std::regex_search(out.text, std::regex("STAGE +HOST +PID +TOPIC +RECEIVED +LOST +LATE +LOST_%")));
  const std::string pid = std::to_string(sync.pid());
  auto counts_of = [&](const std::string& topic) {
    std::smatch match;
    const std::regex row("\\nsync +\\S+ +" + pid + " +" + topic +
                         " +([0-9]+) +([0-9]+) +([0-9]+) +[0-9.]+\\n");
    REQUIRE(std::regex_search(out.text, match, row));
    return std::array<unsigned long, 3>{std::stoul(match[1]), std::stoul(match[2]), std::stoul(match[3])};
  };
  const auto camera = counts_of("usvt/camera/image");
  // Every frame was sent after sync's reader matched: each one is received or counted as lost.
  CHECK(camera[0] >= kFrames / 2);
  CHECK(camera[0] + camera[1] <= kFrames);
  for (const char* topic : {"usvt/radar/scan", "usvt/gps/fix", "usvt/imu/sample"})
    CHECK(counts_of(topic)[0] > 0);
}
