#include "usvt/bus/types.hpp"

#include <dds/ddsi/ddsi_xt_typeinfo.h>

#include <map>
#include <set>

#include "usvt/dds/entity.hpp"

namespace usvt::bus {
namespace {

// dds_typeinfo_t / dds_typeobj_t / dds_typeid_t wrap these XTypes structs (ddsi_xt_impl.h).
const DDS_XTypes_TypeInformation& xtypes(const dds_typeinfo_t* info) {
  return *reinterpret_cast<const DDS_XTypes_TypeInformation*>(info);
}
const DDS_XTypes_TypeObject& xtypes(const dds_typeobj_t* obj) {
  return *reinterpret_cast<const DDS_XTypes_TypeObject*>(obj);
}
const dds_typeid_t* as_typeid(const DDS_XTypes_TypeIdentifier& id) {
  return reinterpret_cast<const dds_typeid_t*>(&id);
}

TypePtr make_primitive(TypeKind kind) {
  auto type = std::make_shared<Type>();
  type->kind = kind;
  return type;
}

std::string hash_key(const DDS_XTypes_TypeIdentifier& id) {
  return std::string(reinterpret_cast<const char*>(id._u.equivalence_hash), sizeof(id._u.equivalence_hash));
}

Extensibility extensibility_of(std::uint16_t flags) {
  if ((flags & DDS_XTypes_IS_FINAL) != 0) return Extensibility::kFinal;
  if ((flags & DDS_XTypes_IS_MUTABLE) != 0) return Extensibility::kMutable;
  return Extensibility::kAppendable;  // the XTypes default
}

class Resolver {
 public:
  Resolver(dds_entity_t entity, dds_duration_t timeout) : entity_(entity), timeout_(timeout) {}

  Expected<TypePtr> from_identifier(const DDS_XTypes_TypeIdentifier& id) {
    switch (id._d) {
      case DDS_XTypes_TK_BOOLEAN:
        return make_primitive(TypeKind::kBool);
      case DDS_XTypes_TK_BYTE:
        return make_primitive(TypeKind::kByte);
      case DDS_XTypes_TK_INT16:
        return make_primitive(TypeKind::kInt16);
      case DDS_XTypes_TK_INT32:
        return make_primitive(TypeKind::kInt32);
      case DDS_XTypes_TK_INT64:
        return make_primitive(TypeKind::kInt64);
      case DDS_XTypes_TK_UINT16:
        return make_primitive(TypeKind::kUInt16);
      case DDS_XTypes_TK_UINT32:
        return make_primitive(TypeKind::kUInt32);
      case DDS_XTypes_TK_UINT64:
        return make_primitive(TypeKind::kUInt64);
      case DDS_XTypes_TK_FLOAT32:
        return make_primitive(TypeKind::kFloat32);
      case DDS_XTypes_TK_FLOAT64:
        return make_primitive(TypeKind::kFloat64);
      case DDS_XTypes_TK_CHAR8:
        return make_primitive(TypeKind::kChar);
      case DDS_XTypes_TI_STRING8_SMALL:
      case DDS_XTypes_TI_STRING8_LARGE: {
        auto type = std::make_shared<Type>();
        type->kind = TypeKind::kString;
        type->bound =
            id._d == DDS_XTypes_TI_STRING8_SMALL ? id._u.string_sdefn.bound : id._u.string_ldefn.bound;
        return TypePtr(type);
      }
      case DDS_XTypes_TI_PLAIN_SEQUENCE_SMALL:
      case DDS_XTypes_TI_PLAIN_SEQUENCE_LARGE: {
        const bool small = id._d == DDS_XTypes_TI_PLAIN_SEQUENCE_SMALL;
        const DDS_XTypes_TypeIdentifier* element =
            small ? id._u.seq_sdefn.element_identifier : id._u.seq_ldefn.element_identifier;
        auto type = std::make_shared<Type>();
        type->kind = TypeKind::kSequence;
        type->bound = small ? id._u.seq_sdefn.bound : id._u.seq_ldefn.bound;
        auto element_type = element_of(element);
        if (!element_type) return element_type.status();
        type->element = *element_type;
        return TypePtr(type);
      }
      case DDS_XTypes_TI_PLAIN_ARRAY_SMALL:
      case DDS_XTypes_TI_PLAIN_ARRAY_LARGE: {
        auto type = std::make_shared<Type>();
        type->kind = TypeKind::kArray;
        const DDS_XTypes_TypeIdentifier* element = nullptr;
        if (id._d == DDS_XTypes_TI_PLAIN_ARRAY_SMALL) {
          const auto& bounds = id._u.array_sdefn.array_bound_seq;
          for (std::uint32_t i = 0; i < bounds._length; ++i)
            type->dimensions.push_back(bounds._buffer[i]);
          element = id._u.array_sdefn.element_identifier;
        } else {
          const auto& bounds = id._u.array_ldefn.array_bound_seq;
          for (std::uint32_t i = 0; i < bounds._length; ++i)
            type->dimensions.push_back(bounds._buffer[i]);
          element = id._u.array_ldefn.element_identifier;
        }
        auto element_type = element_of(element);
        if (!element_type) return element_type.status();
        type->element = *element_type;
        return TypePtr(type);
      }
      case DDS_XTypes_EK_COMPLETE:
        return from_hash(id);
      case DDS_XTypes_EK_MINIMAL:
        return error(StatusCode::kUnsupported,
                     "minimal type identifier: member names need the complete type");
      default:
        return error(StatusCode::kUnsupported, "type identifier kind " +
                                                   std::to_string(static_cast<int>(id._d)) +
                                                   " (wide strings, maps, recursive types) is not supported");
    }
  }

 private:
  Expected<TypePtr> element_of(const DDS_XTypes_TypeIdentifier* element) {
    if (element == nullptr) return error(StatusCode::kParseError, "collection without element type");
    return from_identifier(*element);
  }

  Expected<TypePtr> from_hash(const DDS_XTypes_TypeIdentifier& id) {
    const std::string key = hash_key(id);
    if (auto found = cache_.find(key); found != cache_.end()) return found->second;
    if (in_progress_.count(key) != 0) return error(StatusCode::kUnsupported, "recursive type");
    dds_typeobj_t* object = nullptr;
    const dds_return_t rc = dds_get_typeobj(entity_, as_typeid(id), timeout_, &object);
    if (rc == DDS_RETCODE_TIMEOUT) return error(StatusCode::kTimeout, "type object did not arrive in time");
    if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "dds_get_typeobj");
    in_progress_.insert(key);
    auto type = from_object(xtypes(object));
    in_progress_.erase(key);
    (void)dds_free_typeobj(object);
    if (type) cache_[key] = *type;
    return type;
  }

  Expected<TypePtr> from_object(const DDS_XTypes_TypeObject& object) {
    if (object._d != DDS_XTypes_EK_COMPLETE)
      return error(StatusCode::kUnsupported, "not a complete type object");
    const DDS_XTypes_CompleteTypeObject& complete = object._u.complete;
    switch (complete._d) {
      case DDS_XTypes_TK_STRUCTURE:
        return from_struct(complete._u.struct_type);
      case DDS_XTypes_TK_ENUM: {
        const auto& source = complete._u.enumerated_type;
        auto type = std::make_shared<Type>();
        type->kind = TypeKind::kEnum;
        type->name = source.header.detail.type_name;
        type->bit_bound = source.header.common.bit_bound;
        for (std::uint32_t i = 0; i < source.literal_seq._length; ++i) {
          const auto& literal = source.literal_seq._buffer[i];
          type->enumerators.push_back({literal.detail.name, literal.common.value});
        }
        return TypePtr(type);
      }
      case DDS_XTypes_TK_ALIAS: {
        const auto& source = complete._u.alias_type;
        auto type = std::make_shared<Type>();
        type->kind = TypeKind::kAlias;
        type->name = source.header.detail.type_name;
        auto target = from_identifier(source.body.common.related_type);
        if (!target) return target.status();
        type->element = *target;
        return TypePtr(type);
      }
      case DDS_XTypes_TK_SEQUENCE: {
        const auto& source = complete._u.sequence_type;
        auto type = std::make_shared<Type>();
        type->kind = TypeKind::kSequence;
        type->bound = source.header.common.bound;
        auto element = from_identifier(source.element.common.type);
        if (!element) return element.status();
        type->element = *element;
        return TypePtr(type);
      }
      case DDS_XTypes_TK_ARRAY: {
        const auto& source = complete._u.array_type;
        auto type = std::make_shared<Type>();
        type->kind = TypeKind::kArray;
        for (std::uint32_t i = 0; i < source.header.common.bound_seq._length; ++i)
          type->dimensions.push_back(source.header.common.bound_seq._buffer[i]);
        auto element = from_identifier(source.element.common.type);
        if (!element) return element.status();
        type->element = *element;
        return TypePtr(type);
      }
      default:
        return error(StatusCode::kUnsupported, "type kind " + std::to_string(static_cast<int>(complete._d)) +
                                                   " (unions, bitmasks, bitsets, maps) is not supported");
    }
  }

  Expected<TypePtr> from_struct(const DDS_XTypes_CompleteStructType& source) {
    auto type = std::make_shared<Type>();
    type->kind = TypeKind::kStruct;
    type->name = source.header.detail.type_name;
    type->extensibility = extensibility_of(source.struct_flags);
    if (source.header.base_type._d != DDS_XTypes_TK_NONE) {
      auto base = from_identifier(source.header.base_type);
      if (!base) return base.status();
      const Type& base_struct = strip_alias(**base);
      if (base_struct.kind != TypeKind::kStruct)
        return error(StatusCode::kParseError, type->name + ": base type is not a struct");
      type->members = base_struct.members;
    }
    for (std::uint32_t i = 0; i < source.member_seq._length; ++i) {
      const auto& source_member = source.member_seq._buffer[i];
      Member member;
      member.name = source_member.detail.name;
      member.id = source_member.common.member_id;
      member.key = (source_member.common.member_flags & DDS_XTypes_IS_KEY) != 0;
      member.optional = (source_member.common.member_flags & DDS_XTypes_IS_OPTIONAL) != 0;
      auto member_type = from_identifier(source_member.common.member_type_id);
      if (!member_type)
        return error(member_type.status().code(),
                     type->name + "." + member.name + ": " + member_type.status().message());
      member.type = *member_type;
      type->members.push_back(std::move(member));
    }
    return TypePtr(type);
  }

  dds_entity_t entity_;
  dds_duration_t timeout_;
  std::map<std::string, TypePtr> cache_;
  std::set<std::string> in_progress_;
};

}  // namespace

bool is_primitive(TypeKind kind) {
  return primitive_size(kind) != 0;
}

std::size_t primitive_size(TypeKind kind) {
  switch (kind) {
    case TypeKind::kBool:
    case TypeKind::kByte:
    case TypeKind::kChar:
    case TypeKind::kInt8:
    case TypeKind::kUInt8:
      return 1;
    case TypeKind::kInt16:
    case TypeKind::kUInt16:
      return 2;
    case TypeKind::kInt32:
    case TypeKind::kUInt32:
    case TypeKind::kFloat32:
      return 4;
    case TypeKind::kInt64:
    case TypeKind::kUInt64:
    case TypeKind::kFloat64:
      return 8;
    default:
      return 0;
  }
}

const char* to_string(TypeKind kind) {
  switch (kind) {
    case TypeKind::kBool:
      return "boolean";
    case TypeKind::kByte:
      return "octet";
    case TypeKind::kChar:
      return "char";
    case TypeKind::kInt8:
      return "int8";
    case TypeKind::kUInt8:
      return "uint8";
    case TypeKind::kInt16:
      return "int16";
    case TypeKind::kUInt16:
      return "uint16";
    case TypeKind::kInt32:
      return "int32";
    case TypeKind::kUInt32:
      return "uint32";
    case TypeKind::kInt64:
      return "int64";
    case TypeKind::kUInt64:
      return "uint64";
    case TypeKind::kFloat32:
      return "float";
    case TypeKind::kFloat64:
      return "double";
    case TypeKind::kString:
      return "string";
    case TypeKind::kEnum:
      return "enum";
    case TypeKind::kStruct:
      return "struct";
    case TypeKind::kSequence:
      return "sequence";
    case TypeKind::kArray:
      return "array";
    case TypeKind::kAlias:
      return "typedef";
  }
  return "?";
}

const Type& strip_alias(const Type& type) {
  const Type* current = &type;
  while (current->kind == TypeKind::kAlias && current->element)
    current = current->element.get();
  return *current;
}

Expected<TypePtr> resolve_type(dds_entity_t entity, const dds_typeinfo_t* type_info, dds_duration_t timeout) {
  if (type_info == nullptr) return error(StatusCode::kNotFound, "no type information");
  const DDS_XTypes_TypeIdentifier& top = xtypes(type_info).complete.typeid_with_size.type_id;
  if (top._d != DDS_XTypes_EK_COMPLETE) return error(StatusCode::kNotFound, "no complete type identifier");
  Resolver resolver(entity, timeout);
  return resolver.from_identifier(top);
}

Expected<TypePtr> resolve_local_type(dds_entity_t topic_reader_or_writer, dds_duration_t timeout) {
  dds_typeinfo_t* info = nullptr;
  const dds_return_t rc = dds_get_typeinfo(topic_reader_or_writer, &info);
  if (rc != DDS_RETCODE_OK) return usvt::dds::dds_error(rc, "dds_get_typeinfo");
  auto type = resolve_type(topic_reader_or_writer, info, timeout);
  (void)dds_free_typeinfo(info);
  return type;
}

}  // namespace usvt::bus
