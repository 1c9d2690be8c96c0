#include "usvt/record/foxglove_convert.hpp"

#include <map>

#include "foxglove_channels.hpp"
#include "usvt/bus/types.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/dds/participant.hpp"
#include "usvt/foxglove/convert.hpp"
#include "usvt/mcap/reader.hpp"
#include "usvt/record/compiled_types.hpp"

namespace usvt::record {

namespace {

// Foxglove channels an earlier conversion (or --foxglove) wrote: made anew, not copied.
bool is_foxglove_channel(const mcap::Channel& channel) {
  return channel.message_encoding == "json" && channel.metadata.count("usvt_source") != 0;
}

std::string type_name_of(const mcap::Reader& reader, const mcap::Channel& channel) {
  const auto t = channel.metadata.find("dds_type");
  if (t != channel.metadata.end()) return t->second;
  const auto s = reader.schemas().find(channel.schema_id);
  return s != reader.schemas().end() ? s->second.name : std::string();
}

// The type tree of each channel of a compiled usvt type that feeds a Foxglove channel, from a local topic.
Expected<std::map<std::uint16_t, bus::TypePtr>> source_types(const mcap::Reader& reader,
                                                             const dds::Participant& participant) {
  std::map<std::uint16_t, bus::TypePtr> types;
  for (const auto& [id, channel] : reader.channels()) {
    if (!foxglove::is_source(channel.topic)) continue;
    const std::string type_name = type_name_of(reader, channel);
    const dds_topic_descriptor_t* desc = compiled_usvt_type(type_name);
    if (desc == nullptr) {
      log::get().warn("'{}': {} is not a usvt type; not converted", channel.topic, type_name);
      continue;
    }
    const dds::Entity topic(
        dds_create_topic(participant.handle(), desc, channel.topic.c_str(), nullptr, nullptr));
    if (!topic.valid()) return dds::dds_error(topic.handle(), "create topic '" + channel.topic + "'");
    auto type = bus::resolve_local_type(topic.handle(), DDS_SECS(2));
    if (!type) return type.status();
    types[id] = std::move(*type);
  }
  return types;
}

Status copy_definitions(mcap::Reader& reader, mcap::Writer& writer) {
  for (const auto& m : reader.metadata())
    USVT_RETURN_IF_ERROR(writer.add_metadata(m));
  for (const auto& [id, schema] : reader.schemas()) {
    if (schema.encoding == "jsonschema" && schema.name.rfind("foxglove.", 0) == 0) continue;
    const auto added = writer.add_schema(schema);
    if (!added) return added.status();
  }
  for (const auto& [id, channel] : reader.channels()) {
    if (is_foxglove_channel(channel)) continue;
    const auto added = writer.add_channel(channel, true);
    if (!added) return added.status();
  }
  return Status::ok();
}

}  // namespace

Expected<FoxgloveConvertStats> convert_to_foxglove(const FoxgloveConvertOptions& options) {
  auto reader = mcap::Reader::open(options.input);
  if (!reader) return reader.status();
  mcap::ReadReport report;
  if (!reader->has_summary()) {  // the definitions come with a sequential pass
    USVT_RETURN_IF_ERROR(reader->read_sequential(
        {}, [](const mcap::Channel&, const mcap::Message&) { return true; }, report));
  }
  auto participant = dds::Participant::create({options.domain, options.dds_config});
  if (!participant) return participant.status();
  const auto types = source_types(*reader, *participant);
  if (!types) return types.status();
  auto writer = mcap::Writer::open(options.output, options.writer);
  if (!writer) return writer.status();
  USVT_RETURN_IF_ERROR(copy_definitions(*reader, *writer));

  FoxgloveChannels foxglove(*writer);
  FoxgloveConvertStats stats;
  Status failure;
  USVT_RETURN_IF_ERROR(reader->read_messages(
      {},
      [&](const mcap::Channel& channel, const mcap::Message& m) {
        if (is_foxglove_channel(channel)) {
          ++stats.replaced;
          return true;
        }
        failure =
            writer->write(channel.id, m.log_time, m.publish_time, m.data.data(), m.data.size(), m.sequence);
        ++stats.messages;
        const auto type = types->find(channel.id);
        if (failure.is_ok() && type != types->end())
          failure = foxglove.write(channel.topic, *type->second, m.data, m.log_time, m.publish_time);
        return failure.is_ok();
      },
      report));
  USVT_RETURN_IF_ERROR(failure);
  for (const auto& issue : report.issues)
    log::get().warn("{}", issue.to_string());
  USVT_RETURN_IF_ERROR(writer->close());
  stats.foxglove_messages = foxglove.messages();
  stats.rejected = foxglove.rejected();
  return stats;
}

}  // namespace usvt::record
