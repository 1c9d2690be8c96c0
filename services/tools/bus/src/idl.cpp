// IDL text for a type tree: named types (structs, enums, typedefs) in dependency order, each in its modules.

#include <set>
#include <sstream>
#include <vector>

#include "usvt/bus/types.hpp"

namespace usvt::bus {
namespace {

std::vector<std::string> split_scope(const std::string& qualified) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t sep = qualified.find("::", start);
    if (sep == std::string::npos) {
      parts.push_back(qualified.substr(start));
      return parts;
    }
    if (sep > start) parts.push_back(qualified.substr(start, sep - start));
    start = sep + 2;
  }
}

bool is_named(const Type& type) {
  return type.kind == TypeKind::kStruct || type.kind == TypeKind::kEnum || type.kind == TypeKind::kAlias;
}

// Post-order walk: every named type after the named types it uses.
void collect(const Type& type, std::vector<const Type*>& order, std::set<const Type*>& seen,
             std::set<std::string>& names) {
  if (seen.count(&type) != 0) return;
  seen.insert(&type);
  if (type.element) collect(*type.element, order, seen, names);
  for (const Member& member : type.members)
    collect(*member.type, order, seen, names);
  if (is_named(type) && names.insert(type.name).second) order.push_back(&type);
}

// Array dimensions and the innermost non-array element.
const Type& array_element(const Type& type, std::vector<std::uint32_t>& dimensions) {
  const Type* current = &type;
  while (current->kind == TypeKind::kArray && current->element) {
    dimensions.insert(dimensions.end(), current->dimensions.begin(), current->dimensions.end());
    current = current->element.get();
  }
  return *current;
}

std::string declarator(const Type& type, const std::string& name, std::string& spec) {
  std::vector<std::uint32_t> dimensions;
  const Type& element = array_element(type, dimensions);
  spec = idl_type_spec(element);
  std::string text = name;
  for (std::uint32_t d : dimensions)
    text += "[" + std::to_string(d) + "]";
  return text;
}

const char* extensibility_annotation(Extensibility extensibility) {
  switch (extensibility) {
    case Extensibility::kFinal:
      return "@final";
    case Extensibility::kAppendable:
      return "@appendable";
    case Extensibility::kMutable:
      return "@mutable";
  }
  return "";
}

void write_declaration(const Type& type, const std::string& indent, std::ostringstream& out) {
  const std::string local_name = split_scope(type.name).back();
  if (type.kind == TypeKind::kEnum) {
    out << indent;
    if (type.bit_bound != 32) out << "@bit_bound(" << type.bit_bound << ") ";
    out << "enum " << local_name << " {\n";
    std::int32_t next = 0;
    for (std::size_t i = 0; i < type.enumerators.size(); ++i) {
      const Enumerator& e = type.enumerators[i];
      out << indent << "  ";
      if (e.value != next) out << "@value(" << e.value << ") ";
      out << e.name << (i + 1 < type.enumerators.size() ? ",\n" : "\n");
      next = e.value + 1;
    }
    out << indent << "};\n";
  } else if (type.kind == TypeKind::kAlias) {
    std::string spec;
    const std::string decl = declarator(*type.element, local_name, spec);
    out << indent << "typedef " << spec << " " << decl << ";\n";
  } else {
    out << indent << extensibility_annotation(type.extensibility) << " struct " << local_name << " {\n";
    for (std::size_t i = 0; i < type.members.size(); ++i) {
      const Member& member = type.members[i];
      std::string spec;
      const std::string decl = declarator(*member.type, member.name, spec);
      out << indent << "  ";
      if (member.key) out << "@key ";
      if (member.optional) out << "@optional ";
      if (type.extensibility == Extensibility::kMutable && member.id != i) out << "@id(" << member.id << ") ";
      out << spec << " " << decl << ";\n";
    }
    out << indent << "};\n";
  }
}

}  // namespace

std::string idl_type_spec(const Type& type) {
  switch (type.kind) {
    case TypeKind::kString:
      return type.bound == 0 ? std::string("string") : "string<" + std::to_string(type.bound) + ">";
    case TypeKind::kSequence: {
      const std::string element = type.element ? idl_type_spec(*type.element) : std::string("octet");
      // Anonymous arrays cannot be sequence elements in IDL; they only occur behind a typedef.
      return type.bound == 0 ? "sequence<" + element + ">"
                             : "sequence<" + element + ", " + std::to_string(type.bound) + ">";
    }
    case TypeKind::kArray: {
      std::vector<std::uint32_t> dimensions;
      return idl_type_spec(array_element(type, dimensions));
    }
    case TypeKind::kStruct:
    case TypeKind::kEnum:
    case TypeKind::kAlias:
      return type.name;
    default:
      return to_string(type.kind);
  }
}

std::string idl_text(const Type& type) {
  std::vector<const Type*> order;
  std::set<const Type*> seen;
  std::set<std::string> names;
  collect(type, order, seen, names);

  std::ostringstream out;
  std::vector<std::string> open;  // currently open modules
  for (const Type* named : order) {
    std::vector<std::string> scope = split_scope(named->name);
    scope.pop_back();
    std::size_t common = 0;
    while (common < open.size() && common < scope.size() && open[common] == scope[common])
      ++common;
    while (open.size() > common) {
      open.pop_back();
      out << std::string(2 * open.size(), ' ') << "};\n";
    }
    while (open.size() < scope.size()) {
      out << std::string(2 * open.size(), ' ') << "module " << scope[open.size()] << " {\n";
      open.push_back(scope[open.size()]);
    }
    write_declaration(*named, std::string(2 * open.size(), ' '), out);
  }
  while (!open.empty()) {
    open.pop_back();
    out << std::string(2 * open.size(), ' ') << "};\n";
  }
  return out.str();
}

}  // namespace usvt::bus
