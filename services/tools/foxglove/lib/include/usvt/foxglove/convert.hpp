#pragma once
// usvt samples as Foxglove well-known messages (JSON): the camera image, image annotations (detections,
// tracks with ids and classes, projected radar points), the radar point cloud, bird's-eye scenes of radar
// clusters and of tracks, and the radar-camera transform. Used by `usvt-record --foxglove` and by
// `usvt-foxglove`.
//
// Frames: "camera" (the optical frame of the image: x right, y down, z forward) and "radar" (x forward, y
// left, z up), joined by the calibration's radar_to_camera transform.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "usvt/bus/cdr.hpp"
#include "usvt/common/status.hpp"

namespace usvt::foxglove {

struct Channel {
  const char* topic;        // Foxglove topic, "/usvt/camera/tracks"
  const char* schema;       // "foxglove.ImageAnnotations"
  const char* source;       // the usvt topic it is made from
  const char* description;  // one line for docs and logs
};

// Every channel the converter produces, in a fixed order (Message::channel indexes it).
[[nodiscard]] const std::vector<Channel>& channels();
// True if samples of the usvt topic `source` feed some channel.
[[nodiscard]] bool is_source(const std::string& source);

struct Message {
  std::size_t channel = 0;  // index into channels()
  std::string json;         // UTF-8 JSON object of the channel's schema
};

// Decode options for samples given to convert(): whole sequences, octet sequences as bytes.
[[nodiscard]] bus::DecodeOptions decode_options();

struct ConverterCounters {
  std::uint64_t samples = 0;   // usvt samples converted
  std::uint64_t messages = 0;  // Foxglove messages made
  std::uint64_t rejected = 0;  // samples missing a field the conversion needs
};

class Converter {
 public:
  // The Foxglove messages made from one sample of usvt topic `source`, decoded with decode_options();
  // `stamp_ns` stands in for samples without a header (the calibration). None for topics that feed no
  // channel. kParseError naming the missing field when the sample lacks one (counted as rejected).
  [[nodiscard]] Expected<std::vector<Message>> convert(const std::string& source, const bus::Value& sample,
                                                       std::int64_t stamp_ns);
  [[nodiscard]] const ConverterCounters& counters() const { return counters_; }

 private:
  ConverterCounters counters_;
};

}  // namespace usvt::foxglove
