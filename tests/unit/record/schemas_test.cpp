#include <catch2/catch.hpp>

#include "usvt/record/compiled_types.hpp"
#include "usvt/record/schemas.hpp"

TEST_CASE("usvt types get the whole usvt IDL as their omgidl schema", "[record]") {
  const auto text = usvt::record::usvt_idl_schema("usvt::msg::RadarScan");
  REQUIRE(text.has_value());
  CHECK(text->find("@appendable struct RadarScan") != std::string::npos);
  CHECK(text->find("struct Header") < text->find("struct RadarScan"));  // dependencies first
  CHECK(text->find("#include") == std::string::npos);
  CHECK(text->find("#ifndef") == std::string::npos);
  CHECK(usvt::record::usvt_idl_schema("usvt::msg::StageState").has_value());  // enums too
}

TEST_CASE("foreign and unknown types have no embedded schema", "[record]") {
  CHECK_FALSE(usvt::record::usvt_idl_schema("probe::Thing").has_value());
  CHECK_FALSE(usvt::record::usvt_idl_schema("usvt::msg::Radar").has_value());  // a prefix of RadarScan
  CHECK_FALSE(usvt::record::usvt_idl_schema("").has_value());
}

TEST_CASE("compiled usvt types are found by DDS type name", "[record]") {
  const auto* desc = usvt::record::compiled_usvt_type("usvt::msg::StageHealth");
  REQUIRE(desc != nullptr);
  CHECK(std::string(desc->m_typename) == "usvt::msg::StageHealth");
  CHECK(usvt::record::compiled_usvt_type("usvt::msg::Nope") == nullptr);
}
