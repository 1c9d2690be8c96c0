#pragma once
// The Foxglove channels of a recording (usvt-record --foxglove, usvt-record foxglove): each sample of a
// source topic converted (usvt::foxglove), its JSON schema and channel added before the channel's first
// message.

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "usvt/bus/types.hpp"
#include "usvt/common/status.hpp"
#include "usvt/foxglove/convert.hpp"
#include "usvt/mcap/writer.hpp"

namespace usvt::record {

class FoxgloveChannels {
 public:
  explicit FoxgloveChannels(mcap::Writer& writer) : writer_(writer) {}

  // Converts one serialized sample (XCDR1 or XCDR2) of `topic` and writes what it gives. A sample that does
  // not convert is counted (rejected) and its topic's first one logged; only write failures are errors.
  [[nodiscard]] Status write(const std::string& topic, const bus::Type& type,
                             const std::vector<std::uint8_t>& bytes, std::uint64_t log_time,
                             std::uint64_t publish_time);
  [[nodiscard]] std::uint64_t messages() const { return messages_; }
  [[nodiscard]] std::uint64_t rejected() const { return rejected_; }

 private:
  Expected<std::uint16_t> channel(std::size_t index);

  mcap::Writer& writer_;
  foxglove::Converter converter_;
  std::map<std::size_t, std::uint16_t> channel_ids_;
  std::map<std::string, std::uint16_t> schema_ids_;
  std::map<std::size_t, std::uint32_t> sequence_;
  std::set<std::string> warned_;
  std::uint64_t messages_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace usvt::record
