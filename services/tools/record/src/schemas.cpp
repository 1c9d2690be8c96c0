#include "usvt/record/schemas.hpp"

#include <sstream>

namespace usvt::record {

// Generated at configure time from idl/*.idl.
extern const char* const kUsvtIdlText;

namespace {

std::string without_preprocessor_lines(const std::string& text) {
  std::istringstream in(text);
  std::string out;
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '#') continue;
    out += line;
    out += '\n';
  }
  return out;
}

}  // namespace

std::optional<std::string> usvt_idl_schema(const std::string& type_name) {
  const std::string prefix = "usvt::msg::";
  if (type_name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string name = type_name.substr(prefix.size());
  static const std::string text = without_preprocessor_lines(kUsvtIdlText);
  // The type must be declared in the usvt::msg module as a struct or enum.
  for (const char* keyword : {"struct ", "enum "}) {
    const std::string decl = keyword + name;
    std::size_t at = text.find(decl);
    while (at != std::string::npos) {
      const char after = at + decl.size() < text.size() ? text[at + decl.size()] : '\0';
      if (after == ' ' || after == '{' || after == '\n') return text;
      at = text.find(decl, at + 1);
    }
  }
  return std::nullopt;
}

}  // namespace usvt::record
