#pragma once
// A type tree built from the XTypes complete TypeObject of a topic on the bus, and its IDL text. The tree
// needs no compiled type support: it is what the spy decodes samples with and what the recorder stores as an
// MCAP "omgidl" schema.

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::bus {

enum class TypeKind {
  kBool,
  kByte,  // octet
  kChar,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat32,
  kFloat64,
  kString,  // bound: 0 unbounded
  kEnum,
  kStruct,
  kSequence,  // bound: 0 unbounded; element
  kArray,     // dimensions; element
  kAlias,     // typedef: element is the aliased type
};

enum class Extensibility { kFinal, kAppendable, kMutable };

struct Type;
using TypePtr = std::shared_ptr<const Type>;

struct Member {
  std::string name;
  std::uint32_t id = 0;  // XTypes member id (mutable types serialise it)
  bool key = false;
  bool optional = false;
  TypePtr type;
};

struct Enumerator {
  std::string name;
  std::int32_t value = 0;
};

struct Type {
  TypeKind kind = TypeKind::kInt32;
  std::string name;  // qualified ("usvt::msg::StageHealth") for structs, enums and aliases; empty otherwise
  Extensibility extensibility = Extensibility::kFinal;  // structs
  std::vector<Member> members;                          // structs (base type members first)
  std::vector<Enumerator> enumerators;                  // enums
  std::uint32_t bit_bound = 32;                         // enums: 1..32
  std::uint32_t bound = 0;                              // strings, sequences
  std::vector<std::uint32_t> dimensions;                // arrays
  TypePtr element;                                      // sequences, arrays, aliases
};

// bool, octet, char, integers and floats: the types CDR writes without any header.
[[nodiscard]] bool is_primitive(TypeKind kind);
// Size in bytes of a primitive; 0 for other kinds.
[[nodiscard]] std::size_t primitive_size(TypeKind kind);
// "int32", "struct", ...
[[nodiscard]] const char* to_string(TypeKind kind);
// Follows typedefs to the type they name.
[[nodiscard]] const Type& strip_alias(const Type& type);

// Builds the tree of the type described by `type_info` (complete type identifiers), fetching type objects
// (and those of nested types) through `entity`'s domain; remote ones are requested by the XTypes type
// lookup service and waited for up to `timeout`. Fails with kTimeout when a type object does not arrive,
// kUnsupported for unions, maps, bitsets, wide strings and recursive types, kNotFound when the type info
// has no complete type identifier.
[[nodiscard]] Expected<TypePtr> resolve_type(dds_entity_t entity, const dds_typeinfo_t* type_info,
                                             dds_duration_t timeout);
// The type of a local topic, reader or writer (dds_get_typeinfo).
[[nodiscard]] Expected<TypePtr> resolve_local_type(dds_entity_t topic_reader_or_writer,
                                                   dds_duration_t timeout);

// IDL text declaring `type` and every named type it uses, dependencies first, in their modules, with
// @final/@appendable/@mutable, @key and @optional. Accepted by idlc and by omgidl parsers.
[[nodiscard]] std::string idl_text(const Type& type);
// How a member's type is spelled in IDL (without array dimensions): "sequence<usvt::msg::Counter>".
[[nodiscard]] std::string idl_type_spec(const Type& type);

}  // namespace usvt::bus
