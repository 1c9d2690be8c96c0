#pragma once
// When a sample entered this run of the pipeline, the origin of the stages' latency figures.
//
// A sample ingest wrote entered when ingest published it: its header's source_stamp_ns, which the stages pass
// on to what they derive from it. A sample usvt-play wrote carries the stamp of the recorded run (a replay
// keeps the bytes as recorded), so measured against it a latency would be the recording's age; such a sample
// entered this run when usvt-play wrote it: its DDS source timestamp. usvt-play marks its writers with the
// user data kPlayerUserData; a stage passes the entry time on as its outputs' source_stamp_ns, so the stages
// after it measure from the same origin.
//
//   dds::EntryTime entry;  // one per reader
//   for (auto& s : take_all(*camera, health)) {
//     const std::int64_t entered_ns = entry.of(camera->reader, s, s->header.source_stamp_ns);

#include <dds/dds.h>

#include <cstdint>
#include <map>

#include "usvt/dds/endpoint.hpp"

namespace usvt::dds {

// The user data (writer QoS) of usvt-play's writers.
inline constexpr const char* kPlayerUserData = "usvt-play";

// Whether the writer `publication` matched by `reader` carries kPlayerUserData (false if it is unknown).
bool written_by_player(dds_entity_t reader, dds_instance_handle_t publication);

class EntryTime {
 public:
  // The entry time of `sample` taken from `reader`, whose header says `header_source_ns`.
  template <typename T>
  std::int64_t of(const Reader<T>& reader, const Owned<T>& sample, std::int64_t header_source_ns) {
    if (sample.publication_handle() == 0 || sample.source_timestamp_ns() <= 0) return header_source_ns;
    auto it = player_.find(sample.publication_handle());
    if (it == player_.end())
      it = player_
               .emplace(sample.publication_handle(),
                        written_by_player(reader.handle(), sample.publication_handle()))
               .first;
    return it->second ? sample.source_timestamp_ns() : header_source_ns;
  }

 private:
  std::map<dds_instance_handle_t, bool> player_;  // writer -> is usvt-play
};

}  // namespace usvt::dds
