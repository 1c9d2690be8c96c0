#pragma once
// Re-encoding of one serialized sample between XCDR2 and XCDR1, driven by its type tree (usvt::bus).
//
// Cyclone writes the @appendable usvt types as XCDR2 (DELIMITED_CDR2): a DHEADER (uint32 byte length) before
// every appendable struct and before every sequence or array whose elements are not primitive, 8-byte values
// aligned to 4. XCDR1 (PLAIN_CDR) carries the same values with no DHEADER and 8-byte values aligned to 8.
// The recorder stores XCDR1, which every CDR reader (Foxglove's omgidl decoder among them) reads; the player
// turns it back into the XCDR2 bytes its writer sends. Both directions keep the endianness.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "usvt/bus/types.hpp"
#include "usvt/common/status.hpp"

namespace usvt::record {

enum class CdrVersion { kXcdr1, kXcdr2 };

// True when `type` can be re-encoded: structs that are @final or @appendable, without @optional members,
// holding primitives, enums, strings, sequences, arrays and such structs. Mutable types, whose XCDR1 and
// XCDR2 forms differ in more than headers, are not.
[[nodiscard]] bool can_transcode(const bus::Type& type);

// The XCDR version of a serialized sample's encapsulation header: kXcdr1 for CDR_BE/CDR_LE, kXcdr2 for
// CDR2/D_CDR2 (either endianness). kUnsupported for parameter-list encodings, kParseError for a short sample
// or an unknown identifier.
[[nodiscard]] Expected<CdrVersion> cdr_version(const std::uint8_t* data, std::size_t size);

// `data` (encapsulation header included) re-encoded as `target`; a copy when it already is. The output header
// is CDR_LE/BE for XCDR1 and D_CDR2 (appendable top-level type) or CDR2 (final) for XCDR2; its options
// field holds the count of padding bytes that round the payload to a multiple of 4, as Cyclone writes it.
// kUnsupported when !can_transcode(type); kParseError naming the offset when the bytes do not fit the type
// (truncated, a bound exceeded, an appendable struct shorter or longer than this version of the type,
// trailing bytes).
[[nodiscard]] Expected<std::vector<std::uint8_t>> transcode_cdr(const std::uint8_t* data, std::size_t size,
                                                                const bus::Type& type, CdrVersion target);

}  // namespace usvt::record
