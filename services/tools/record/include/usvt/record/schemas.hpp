#pragma once
// MCAP "omgidl" schema text for the usvt message types, from the project's IDL files embedded at build time.

#include <optional>
#include <string>

namespace usvt::record {

// The IDL text of every usvt message type (preprocessor lines removed, dependencies first) if `type_name`
// ("usvt::msg::RadarScan") is one of them; nullopt otherwise.
std::optional<std::string> usvt_idl_schema(const std::string& type_name);

}  // namespace usvt::record
