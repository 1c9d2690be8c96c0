#pragma once
// Records topics of a DDS domain into MCAP as raw CDR, for any type: topics and types are discovered from
// the DCPSPublication built-in topic and the XTypes type information, no compiled types needed.

#include <dds/dds.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/mcap/writer.hpp"

namespace usvt::record {

// How samples are stored. kXcdr1: XCDR2 samples of final/appendable types are re-encoded as XCDR1 (plain CDR,
// which Foxglove's omgidl decoder reads; usvt-play restores the XCDR2 bytes), each only when it converts back
// to exactly the received bytes; kWire: the bytes as received.
enum class StoredCdr { kXcdr1, kWire };

struct RecorderOptions {
  bool all = false;                 // every topic (built-in DCPS topics excepted)
  std::vector<std::string> topics;  // exact topic names
  std::string regex;                // ECMAScript regex on the topic name (whole name)
  std::string output;               // MCAP file (numbered when splitting)
  mcap::WriterOptions writer;
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  std::string dds_config;           // file, file:// URI or XML; empty: $CYCLONEDDS_URI
  std::int32_t queue_depth = 1000;  // reader keep-last depth per topic [samples]
  // The readers count in the stages' waits for their readers (lockstep replay): the recording then holds
  // every sample, and each stage's reader count must include the recorder. Else they are observers
  // (dds/user_data.hpp).
  bool counted = false;
  dds_duration_t type_timeout = DDS_SECS(3);  // waiting for a discovered topic's type
  std::string command_line;                   // stored in the recording's metadata
  StoredCdr stored_cdr = StoredCdr::kXcdr1;
  // Also write Foxglove channels (usvt::foxglove: camera with detections, tracks and projected radar points,
  // radar point cloud, bird's-eye clusters and tracks, the radar-camera transform) as JSON messages.
  bool foxglove = false;
};

struct RecordedTopic {
  std::string topic;
  std::string type_name;
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t lost = 0;        // DDS sample-lost status of the reader
  std::uint64_t transcoded = 0;  // stored as XCDR1 re-encoded from the XCDR2 received
  std::uint64_t kept_wire = 0;  // stored as received though XCDR1 was asked for (see RecordedTopic::why_kept)
  std::string why_kept;         // the first reason a sample was kept as received
  bool has_schema = false;
};

struct RecorderStats {
  std::vector<RecordedTopic> topics;
  std::uint64_t foxglove_messages = 0;  // written on the Foxglove channels (--foxglove)
  std::uint64_t foxglove_rejected = 0;  // samples that could not be converted (logged)
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t chunks = 0;
  std::vector<std::string> files;
  double duration_s = 0.0;
};

// Records until `stop` becomes true (checked at least every 100 ms), then closes the file(s).
// kInvalidArgument when no topic selection is given, kDdsError/kIoError on setup or write failures.
Expected<RecorderStats> record(const RecorderOptions& options, const std::atomic<bool>& stop);

}  // namespace usvt::record
