// libFuzzer target: the PointCloud2 decoder of usvt-ingest's ROS 2 radar source. The input's first 16 bytes
// give height, width, point_step and row_step (u16 each, small so that the data can cover them), the byte
// order and up to four fields (offset u8, datatype u8 each, names x, y, z, v); the rest is the point data.
// Any layout must decode or be refused, never read outside the data; a decoded cloud has at most
// width * height points.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "usvt/ingest/ros2_decode.hpp"

namespace {

std::uint16_t u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kHead = 16;
  if (size < kHead) return 0;
  namespace r2 = usvt::ingest::ros2;
  r2::PointCloudView cloud;
  cloud.height = u16(data);
  cloud.width = u16(data + 2);
  cloud.point_step = u16(data + 4);
  cloud.row_step = u16(data + 6);
  cloud.is_bigendian = (data[8] & 1) != 0;
  const char* names[] = {"x", "y", "z", "v"};
  const unsigned fields = data[9] % 5;
  for (unsigned i = 0; i < fields; ++i)
    cloud.fields.push_back(
        {names[i], data[10 + i], static_cast<std::uint8_t>(data[14 - (i / 2)] >> (4 * (i % 2)) & 0xF), 1});
  cloud.data = data + kHead;
  cloud.size = size - kHead;
  r2::RadarFieldMap map;
  map.doppler_mps = (data[8] & 2) != 0 ? "v" : "";
  map.derive_polar = (data[8] & 4) != 0;
  const auto decoded = r2::decode_point_cloud(cloud, map);
  if (decoded) {
    USVT_FUZZ_CHECK(decoded->points.size() + decoded->invalid_points ==
                    static_cast<std::uint64_t>(cloud.width) * cloud.height);
  } else {
    USVT_FUZZ_CHECK(!decoded.status().message().empty());
  }
  return 0;
}
