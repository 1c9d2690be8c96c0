#pragma once
// Raw samples of any topic on the bus: a reader created from the topic's discovered type information that
// takes the serialized CDR bytes (dds_takecdr) without compiled type support.

#include <dds/dds.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "usvt/bus/discovery.hpp"
#include "usvt/bus/types.hpp"
#include "usvt/common/status.hpp"
#include "usvt/dds/entity.hpp"

namespace usvt::bus {

struct RawSample {
  // The serialized sample as sent: 4-byte encapsulation header (XCDR1/XCDR2, endianness) + payload.
  std::vector<std::uint8_t> bytes;
  std::int64_t source_timestamp_ns = 0;  // the writer's clock (dds_time at write)
  std::int64_t reception_ns = 0;         // local dds_time() at take
  bool valid_data = true;                // false: a dispose/unregister (bytes hold the key only)
  dds_instance_handle_t publication_handle = 0;
};

struct RawReaderOptions {
  // Unset: reliable if every known writer is reliable, else best effort (a reliable reader would not match
  // best-effort writers).
  std::optional<Reliability> reliability;
  // Unset: transient-local if every known writer is, so latched data (calibration) arrives at once.
  std::optional<Durability> durability;
  bool keep_all = false;
  std::int32_t depth = 64;  // keep-last history depth
  // Marks the reader an observer (usvt/dds/user_data.hpp): writers waiting for their readers do not count it.
  bool observer = false;
  dds_duration_t discovery_timeout = DDS_SECS(5);  // for the topic to appear
  dds_duration_t type_timeout = DDS_SECS(5);       // for type objects to arrive
  // Every wait of create() ends by then (a tool's overall timeout): DDS_NEVER for none.
  dds_time_t deadline = DDS_NEVER;
  // Compiled topic descriptor for a type name ("usvt::msg::StageHealth"), or null. Tried when Cyclone cannot
  // build a topic from the discovered type (Cyclone 0.10.2 refuses some keyed types); samples are still
  // decoded with the discovered type tree.
  std::function<const dds_topic_descriptor_t*(const std::string& type_name)> compiled_type;
};

// A local topic of `endpoint`'s name and type: a remote topic already known, else one built from the
// announced type information, else `compiled_type`'s (when given and it knows the type name), else the remote
// topic once it is discovered, waiting until `deadline` (dds_time). Works without topic discovery (a secure
// bus has it off). kUnsupported when the endpoint announced no type information; kDdsError (Cyclone's code)
// naming the topic and domain when nothing worked.
[[nodiscard]] Expected<usvt::dds::Entity> make_topic(
    dds_entity_t participant, const EndpointInfo& endpoint, dds_time_t deadline,
    const std::function<const dds_topic_descriptor_t*(const std::string& type_name)>& compiled_type = {});

class RawReader {
 public:
  // Waits for an endpoint of `topic`, resolves its type and creates a reader with a QoS that matches its
  // writers. kTimeout naming topic and domain if nothing with that name appears; kDdsError if Cyclone
  // refuses the topic or reader. Works without topic discovery (a secure bus has it off): the topic is made
  // from the announced type information; the remote topic is looked up only if that fails.
  static Expected<RawReader> create(dds_entity_t participant, const std::string& topic,
                                    const RawReaderOptions& options = {});
  // Same, with an endpoint already found by a Discovery.
  static Expected<RawReader> create(dds_entity_t participant, const EndpointInfo& endpoint,
                                    const std::vector<EndpointInfo>& all_endpoints,
                                    const RawReaderOptions& options = {});

  // Blocks until samples are available or `timeout` passes; true if samples are available.
  [[nodiscard]] Expected<bool> wait(dds_duration_t timeout);
  // Appends up to `max` samples to `out`; returns how many.
  [[nodiscard]] Expected<std::size_t> take(std::vector<RawSample>& out, std::size_t max = 64);
  // Writers currently matched.
  [[nodiscard]] Expected<std::uint32_t> matched_writers() const;
  // Writers of the topic that discovery knew of when the reader was created.
  [[nodiscard]] std::uint32_t known_writers() const { return known_writers_; }
  // Blocks until at least `count` writers are matched or `deadline` passes; returns the writers matched.
  // Matching a new reader takes a while on a secure bus (a key exchange per writer).
  [[nodiscard]] Expected<std::uint32_t> wait_for_writers(std::uint32_t count, dds_time_t deadline) const;

  [[nodiscard]] const TypePtr& type() const { return type_; }
  [[nodiscard]] const std::string& topic_name() const { return topic_name_; }
  [[nodiscard]] const std::string& type_name() const { return type_name_; }
  [[nodiscard]] const QosSummary& qos() const { return qos_; }
  [[nodiscard]] dds_entity_t reader() const { return reader_.handle(); }
  [[nodiscard]] dds_entity_t topic() const { return topic_.handle(); }
  // Wakes a wait() from another thread (e.g. a signal handler thread).
  void interrupt() const;

 private:
  RawReader() = default;
  usvt::dds::Entity topic_;
  usvt::dds::Entity reader_;
  usvt::dds::Entity waitset_;
  usvt::dds::Entity guard_;
  dds_entity_t read_condition_ = 0;
  TypePtr type_;
  std::string topic_name_;
  std::string type_name_;
  QosSummary qos_;
  std::uint32_t known_writers_ = 0;
};

}  // namespace usvt::bus
