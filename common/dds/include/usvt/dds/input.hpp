#pragma once
// A stage's input: a topic and its reader, created together; take_all() drains it and take_some() takes a
// batch, counting failures in the stage's health.
//
//   auto radar = usvt::dds::make_input<usvt_msg_RadarScan>(participant, topics::kRadarScan, qos);
//   for (auto& sample : usvt::dds::take_all(*radar, node.health())) { ... }

#include <cstddef>
#include <vector>

#include "usvt/common/log.hpp"
#include "usvt/dds/endpoint.hpp"
#include "usvt/runtime/health.hpp"

namespace usvt::dds {

template <typename T>
struct Input {
  Topic<T> topic;
  Reader<T> reader;
};

template <typename T>
Expected<Input<T>> make_input(const Participant& participant, const char* name, QosProfile qos,
                              int depth = 16) {
  auto topic = Topic<T>::create(participant, name);
  if (!topic) return topic.status();
  auto reader = Reader<T>::create(participant, *topic, qos, depth);
  if (!reader) return reader.status();
  return Input<T>{std::move(*topic), std::move(*reader)};
}

// Takes every sample there is; a failing take is logged with its topic and counted as an error.
template <typename T>
std::vector<Owned<T>> take_all(Input<T>& input, runtime::Health& health) {
  std::vector<Owned<T>> samples;
  for (;;) {
    auto n = input.reader.take(samples, 16);
    if (!n) {
      log::get().error("{}", n.status().to_string());
      health.add_error();
      break;
    }
    if (*n == 0) break;
  }
  return samples;
}

// Takes at most `max` samples (a stage's batch per pass); a failing take is logged with its topic and counted
// as an error, and gives no samples.
template <typename T>
std::vector<Owned<T>> take_some(Input<T>& input, std::size_t max, runtime::Health& health) {
  std::vector<Owned<T>> samples;
  if (auto n = input.reader.take(samples, max); !n) {
    log::get().error("{}", n.status().to_string());
    health.add_error();
    samples.clear();
  }
  return samples;
}

// The first failure among endpoint results (Expected<...> values), for one log line naming what failed.
template <typename... Results>
Status first_error(const Results&... results) {
  Status found = Status::ok();
  const auto pick = [&found](const auto& r) {
    if (found.is_ok() && !r) found = r.status();
  };
  (pick(results), ...);
  return found;
}

}  // namespace usvt::dds
