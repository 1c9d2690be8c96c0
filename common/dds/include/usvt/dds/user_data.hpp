#pragma once
// Tags in an endpoint's USER_DATA QoS that tell usvt's processes what a remote endpoint is:
//   kPlayerUserData (entry_time.hpp)  usvt-play's writers;
//   kObserverUserData                 readers that look at the bus without pacing it: usvt-spy,
//   usvt-foxglove,
//                                     usvt-record unless --counted. A writer's wait for its readers (lockstep
//                                     replay, `--camera-readers N` ...) does not count them, so a viewer that
//                                     joined first cannot stand in for a stage that has not matched yet.

#include <dds/dds.h>

#include <cstdint>

#include "usvt/common/status.hpp"

namespace usvt::dds {

inline constexpr const char* kObserverUserData = "usvt-observer";

// Whether `qos` (may be null) carries exactly the user data `tag`.
bool qos_has_user_data(const dds_qos_t* qos, const char* tag);

// The readers matched by `writer` that are not observers.
Expected<std::uint32_t> matched_stage_readers(dds_entity_t writer);

}  // namespace usvt::dds
