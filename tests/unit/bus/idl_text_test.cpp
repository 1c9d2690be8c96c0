// IDL text from discovered type trees: declarations, annotations, and acceptance by idlc.

#include <dds/dds.h>

#include <unistd.h>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "bus_test_types.h"
#include "detection.h"
#include "health.h"
#include "test_support.hpp"
#include "usvt/bus/types.hpp"
#include "usvt/dds/participant.hpp"

namespace {

constexpr dds_domainid_t kDomain = 31;

std::string idl_of(const dds_topic_descriptor_t& descriptor, const char* topic_name) {
  auto participant = usvt::dds::Participant::create({kDomain, usvt::test::loopback_config()});
  REQUIRE(participant);
  const dds_entity_t topic =
      dds_create_topic(participant->handle(), &descriptor, topic_name, nullptr, nullptr);
  REQUIRE(topic > 0);
  auto type = usvt::bus::resolve_local_type(topic, DDS_SECS(2));
  REQUIRE(type);
  return usvt::bus::idl_text(**type);
}

// idlc's exit status for `text`, or -1 if idlc was not found at configure time.
int idlc_status(const std::string& text, const std::string& stem) {
  const std::string idlc = USVT_IDLC;
  if (idlc.empty()) return -1;
  const std::string dir = "/tmp/usvt-bus-idl-" + std::to_string(getpid());
  REQUIRE(std::system(("mkdir -p " + dir).c_str()) == 0);
  const std::string file = dir + "/" + stem + ".idl";
  std::ofstream(file) << text;
  const int rc = std::system((idlc + " -o " + dir + " " + file + " > " + dir + "/idlc.log 2>&1").c_str());
  if (rc != 0) {
    std::ifstream log(dir + "/idlc.log");
    std::string line;
    while (std::getline(log, line))
      UNSCOPED_INFO(line);
  }
  (void)std::system(("rm -rf " + dir).c_str());
  return rc;
}

}  // namespace

TEST_CASE("health IDL declares enum, structs, keys and extensibility", "[bus][idl]") {
  const std::string idl = idl_of(usvt_msg_StageHealth_desc, "bus_idl/health");
  INFO(idl);
  CHECK_THAT(idl, Catch::StartsWith("module usvt {\n  module msg {\n"));
  CHECK_THAT(idl, Catch::Contains("enum StageState {\n      STAGE_STARTING,\n      STAGE_RUNNING,\n"));
  CHECK_THAT(idl,
             Catch::Contains("@final struct Counter {\n      string<48> name;\n      uint64 value;\n    };"));
  CHECK_THAT(idl, Catch::Contains("@appendable struct StageHealth {\n      @key string<32> stage;\n"));
  CHECK_THAT(idl, Catch::Contains("      @key uint32 pid;\n      usvt::msg::StageState state;\n"));
  CHECK_THAT(idl, Catch::Contains("sequence<usvt::msg::Counter> counters;"));
  // Dependencies come before their users.
  CHECK(idl.find("struct Counter") < idl.find("struct StageHealth"));
  CHECK(idl.find("enum StageState") < idl.find("struct StageHealth"));
  const int rc = idlc_status(idl, "health");
  if (rc == -1) WARN("idlc not found: IDL not compiled");
  CHECK(rc <= 0);
}

TEST_CASE("detections IDL has arrays, nested structs and compiles with idlc", "[bus][idl]") {
  const std::string idl = idl_of(usvt_msg_Detections2D_desc, "bus_idl/detections");
  INFO(idl);
  CHECK_THAT(idl, Catch::Contains("@appendable struct Header {\n      string<64> sequence_name;\n"));
  CHECK_THAT(
      idl, Catch::Contains("@final struct GlobalMotion {\n      boolean valid;\n      double affine[6];\n"));
  CHECK_THAT(idl, Catch::Contains("      usvt::msg::Box2D box;\n      int16 class_id;\n"));
  CHECK_THAT(idl, Catch::Contains("      sequence<usvt::msg::Detection2D> detections;\n"));
  const int rc = idlc_status(idl, "detections");
  if (rc == -1) WARN("idlc not found: IDL not compiled");
  CHECK(rc <= 0);
}

TEST_CASE("mutable and optional members appear in the IDL and compile", "[bus][idl]") {
  const std::string idl = idl_of(bustest_Tunable_desc, "bus_idl/tunable");
  INFO(idl);
  CHECK(idl ==
        "module bustest {\n  @mutable struct Tunable {\n    uint32 count;\n    @optional double gain;\n"
        "    string name;\n    sequence<uint16> values;\n    uint64 big;\n  };\n};\n");
  const int rc = idlc_status(idl, "tunable");
  if (rc == -1) WARN("idlc not found: IDL not compiled");
  CHECK(rc <= 0);
}
