#pragma once
// Writing serialized samples back onto the bus without compiled types.

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>

#include "usvt/common/status.hpp"

namespace usvt::record {

// Writes `size` bytes of serialized CDR (4-byte encapsulation header first, as dds_takecdr gave them) on
// `writer`. The bytes travel in a carrier serdata that Cyclone converts into the writer's own type
// (deserialising them), so malformed bytes fail with kDdsError instead of going out.
[[nodiscard]] Status write_raw_cdr(dds_entity_t writer, const std::uint8_t* data, std::size_t size);

}  // namespace usvt::record
