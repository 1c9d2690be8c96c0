#include "usvt/common/jpeg_header.hpp"

#include <string>

namespace usvt {
namespace {

constexpr std::uint8_t kMarkerPrefix = 0xFF;
constexpr std::uint8_t kSoi = 0xD8;
constexpr std::uint8_t kEoi = 0xD9;
constexpr std::uint8_t kSos = 0xDA;
constexpr std::uint8_t kTem = 0x01;

bool is_sof(std::uint8_t marker) {
  // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
  return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

bool is_standalone(std::uint8_t marker) {
  return marker == kTem || (marker >= 0xD0 && marker <= 0xD8);
}

std::string hex2(std::uint8_t value) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  return std::string{kDigits[value >> 4U], kDigits[value & 0x0FU]};
}

std::uint32_t be16(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 8U) | p[1];
}

}  // namespace

Expected<JpegInfo> check_jpeg(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < 4 || data[0] != kMarkerPrefix || data[1] != kSoi) {
    return error(StatusCode::kParseError, "no SOI marker at the start");
  }
  std::size_t end = size;
  while (end > 2 && data[end - 1] == 0x00)
    --end;  // some writers pad files with zeros after EOI
  if (end < 4 || data[end - 2] != kMarkerPrefix || data[end - 1] != kEoi) {
    return error(StatusCode::kParseError, "no EOI marker at the end (truncated?)");
  }
  std::size_t pos = 2;
  while (pos + 1 < end) {
    if (data[pos] != kMarkerPrefix)
      return error(StatusCode::kParseError, "expected a marker at byte " + std::to_string(pos) + " of " +
                                                std::to_string(size) + ", found 0x" + hex2(data[pos]));
    while (pos + 1 < end && data[pos + 1] == kMarkerPrefix)
      ++pos;  // fill bytes
    if (pos + 1 >= end) break;
    const std::uint8_t marker = data[pos + 1];
    if (is_standalone(marker)) {
      pos += 2;
      continue;
    }
    if (marker == kSos || marker == kEoi) break;
    if (pos + 4 > end) break;
    const std::uint32_t length = be16(data + pos + 2);
    if (length < 2 || pos + 2 + length > end) {
      return error(StatusCode::kParseError, "segment FF" + hex2(marker) + " at byte " + std::to_string(pos) +
                                                " (length " + std::to_string(length) +
                                                ") runs past the end at " + std::to_string(end));
    }
    if (is_sof(marker)) {
      if (length < 7) {
        return error(StatusCode::kParseError, "SOF segment FF" + hex2(marker) + " at byte " +
                                                  std::to_string(pos) + " too short (length " +
                                                  std::to_string(length) + ")");
      }
      JpegInfo info;
      info.height_px = be16(data + pos + 5);
      info.width_px = be16(data + pos + 7);
      if (info.width_px == 0) {
        return error(StatusCode::kParseError,
                     "SOF segment at byte " + std::to_string(pos) + " gives width 0");
      }
      return info;
    }
    pos += 2 + length;
  }
  return error(StatusCode::kParseError, "no SOF marker before the scan data");
}

}  // namespace usvt
