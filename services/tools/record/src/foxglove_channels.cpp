#include "foxglove_channels.hpp"

#include "usvt/bus/cdr.hpp"
#include "usvt/common/log.hpp"
#include "usvt/foxglove/schemas.hpp"

namespace usvt::record {

Status FoxgloveChannels::write(const std::string& topic, const bus::Type& type,
                               const std::vector<std::uint8_t>& bytes, std::uint64_t log_time,
                               std::uint64_t publish_time) {
  const auto value = bus::decode_cdr(bytes.data(), bytes.size(), type, foxglove::decode_options());
  auto messages = value ? converter_.convert(topic, *value, static_cast<std::int64_t>(publish_time))
                        : Expected<std::vector<foxglove::Message>>(value.status());
  if (!messages) {
    if (warned_.insert(topic).second)
      log::get().warn("topic '{}': not converted for Foxglove: {}", topic, messages.status().to_string());
    ++rejected_;
    return Status::ok();
  }
  for (const foxglove::Message& m : *messages) {
    const auto id = channel(m.channel);
    if (!id) return id.status();
    USVT_RETURN_IF_ERROR(writer_.write(*id, log_time, publish_time,
                                       reinterpret_cast<const std::uint8_t*>(m.json.data()), m.json.size(),
                                       sequence_[m.channel]++));
    ++messages_;
  }
  return Status::ok();
}

Expected<std::uint16_t> FoxgloveChannels::channel(std::size_t index) {
  const auto known = channel_ids_.find(index);
  if (known != channel_ids_.end()) return known->second;
  const foxglove::Channel& c = foxglove::channels().at(index);
  std::uint16_t schema_id = 0;
  const auto schema = schema_ids_.find(c.schema);
  if (schema != schema_ids_.end()) {
    schema_id = schema->second;
  } else {
    const auto text = foxglove::json_schema(c.schema);
    if (!text) return error(StatusCode::kInternal, std::string("no JSON schema for ") + c.schema);
    const auto id = writer_.add_schema({0, c.schema, "jsonschema", *text});
    if (!id) return id.status();
    schema_id = schema_ids_[c.schema] = *id;
  }
  mcap::Channel channel;
  channel.schema_id = schema_id;
  channel.topic = c.topic;
  channel.message_encoding = "json";
  channel.metadata = {{"usvt_source", c.source}};
  const auto id = writer_.add_channel(channel);
  if (!id) return id.status();
  log::get().info("Foxglove channel '{}' ({}) from '{}'", c.topic, c.schema, c.source);
  return channel_ids_[index] = *id;
}

}  // namespace usvt::record
