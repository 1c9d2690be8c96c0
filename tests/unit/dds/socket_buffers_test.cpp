// Start-up socket buffer check: Cyclone XML sizes against the kernel limits.
#include <catch2/catch.hpp>

#include "usvt/dds/socket_buffers.hpp"

using namespace usvt::dds;

TEST_CASE("socket buffer request: sizes and units from Cyclone XML", "[dds][socket]") {
  const auto r = parse_socket_buffer_request(
      "<Internal><SocketReceiveBufferSize min=\"8MiB\"/><SocketSendBufferSize min=\"512 kB\"/></Internal>");
  REQUIRE(r.receive_bytes);
  CHECK(*r.receive_bytes == 8u * 1024 * 1024);
  REQUIRE(r.send_bytes);
  CHECK(*r.send_bytes == 512u * 1024);
  const auto defaults = parse_socket_buffer_request("<SocketReceiveBufferSize min=\"default\"/>");
  CHECK_FALSE(defaults.receive_bytes);
  CHECK_FALSE(defaults.send_bytes);
  CHECK_FALSE(parse_socket_buffer_request("<General/>").receive_bytes);
}

TEST_CASE("socket buffer warnings name the sysctl and the value to set", "[dds][socket]") {
  SocketBufferRequest r{8u * 1024 * 1024, 2u * 1024 * 1024};
  const auto warnings = socket_buffer_warnings(r, 4u * 1024 * 1024, 4u * 1024 * 1024, "xavier.xml");
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::Contains("xavier.xml") && Catch::Contains("net.core.rmem_max") &&
                              Catch::Contains("sysctl -w net.core.rmem_max=8388608") &&
                              Catch::Contains("90-usvt.conf"));
  CHECK(socket_buffer_warnings(r, 8u * 1024 * 1024, 2u * 1024 * 1024, "x").empty());
  CHECK(socket_buffer_warnings({}, 0, 0, "x").empty());
}

TEST_CASE("socket buffer check reads the shipped Xavier configuration", "[dds][socket]") {
  const auto xml = cyclone_config_text(std::string(USVT_SOURCE_DIR) + "/deploy/cyclonedds/xavier.xml");
  const auto r = parse_socket_buffer_request(xml);
  REQUIRE(r.receive_bytes);
  CHECK(*r.receive_bytes == 8u * 1024 * 1024);
  CHECK(cyclone_config_text("/nonexistent.xml").empty());
}
