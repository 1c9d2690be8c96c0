#pragma once
// The usvt message types this binary was compiled with, by DDS type name.

#include <dds/dds.h>

#include <string>

namespace usvt::record {

// The topic descriptor of a usvt message type ("usvt::msg::RadarScan"), or nullptr.
const dds_topic_descriptor_t* compiled_usvt_type(const std::string& type_name);

}  // namespace usvt::record
