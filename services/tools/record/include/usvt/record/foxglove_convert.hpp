#pragma once
// Adds the Foxglove channels (usvt::foxglove, docs/foxglove.md) to a recording made without --foxglove:
// `usvt-record foxglove IN OUT`.

#include <dds/dds.h>

#include <cstdint>
#include <string>

#include "usvt/common/status.hpp"
#include "usvt/mcap/writer.hpp"

namespace usvt::record {

struct FoxgloveConvertOptions {
  std::string input;
  std::string output;
  mcap::WriterOptions writer;
  // The type trees of the usvt types come from the compiled types through a local DDS participant (it joins
  // this domain but publishes nothing).
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  std::string dds_config;
};

struct FoxgloveConvertStats {
  std::uint64_t messages = 0;           // copied from the input
  std::uint64_t foxglove_messages = 0;  // written on the Foxglove channels
  std::uint64_t rejected = 0;           // samples that did not convert (logged)
  std::uint64_t replaced = 0;           // Foxglove messages of the input, left out and made anew
};

// Copies every schema, channel, metadata record and message of `input` into `output` and adds the Foxglove
// channels made from the usvt topics in it. kNotFound/kParseError for an unreadable input, kIoError on write
// failures, kDdsError when the participant cannot be made.
[[nodiscard]] Expected<FoxgloveConvertStats> convert_to_foxglove(const FoxgloveConvertOptions& options);

}  // namespace usvt::record
