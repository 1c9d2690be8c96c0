// Every executable answers --version with the project version, and the four stage executables' --help shows
// both of their modes (offline options and the DDS process's), whatever else is on the command line.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include <sys/wait.h>

namespace {

// name -> path of each executable, as CMake wrote them.
std::map<std::string, std::string> tools() {
  std::map<std::string, std::string> out;
  std::ifstream in(USVT_TOOLS_FILE);
  std::string name, path;
  while (in >> name >> path)
    out[name] = path;
  return out;
}

struct Run {
  int exit_code = -1;
  std::string out;  // stdout
};

Run run(const std::string& command) {
  Run r;
  std::FILE* pipe = ::popen((command + " 2>/dev/null").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0)
    r.out.append(buffer, got);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

TEST_CASE("every executable prints its name and the project version with --version", "[cli]") {
  const auto all = tools();
  REQUIRE_FALSE(all.empty());
  for (const auto& [name, path] : all) {
    INFO(name);
    const Run r = run("'" + path + "' --version");
    CHECK(r.exit_code == 0);
    CHECK(r.out == name + " " + USVT_EXPECTED_VERSION + "\n");
  }
}

TEST_CASE("stage executables' --help shows the offline and the DDS mode", "[cli]") {
  const auto all = tools();
  // Executable, an option only its offline mode has, one only its DDS process has.
  const struct {
    const char* name;
    const char* offline_option;
    const char* dds_option;
  } stages[] = {
      {"usvt-cluster", "--input", "--downstream-readers"},
      {"usvt-track", "--det", "--dds-config"},
      {"usvt-sync", "--dataset", "--dds-config"},
      {"usvt-detect", "--images", "--dds-config"},
  };
  for (const auto& stage : stages) {
    INFO(stage.name);
    REQUIRE(all.count(stage.name) == 1);
    const std::string exe = "'" + all.at(stage.name) + "'";
    for (const std::string& args :
         {std::string("--help"), std::string("-h"), std::string("--config x.yaml --help")}) {
      INFO(args);
      const Run r = run(exe + " " + args);
      CHECK(r.exit_code == 0);
      CHECK_THAT(r.out, Catch::Contains("== Offline mode"));
      CHECK_THAT(r.out, Catch::Contains("== DDS mode"));
      CHECK_THAT(r.out, Catch::Contains(stage.offline_option));
      CHECK_THAT(r.out, Catch::Contains(stage.dds_option));
      CHECK_THAT(r.out, Catch::Contains("(DDS process)"));
    }
    // With the offline selector given, --help still shows both.
    const Run offline = run(exe + " " + stage.offline_option + " x --help");
    CHECK(offline.exit_code == 0);
    CHECK_THAT(offline.out, Catch::Contains("== DDS mode"));
    CHECK_THAT(offline.out, Catch::Contains(stage.dds_option));
  }
}
