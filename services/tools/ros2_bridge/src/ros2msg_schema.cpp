#include "ros2msg_schema.hpp"

#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace usvt::ros2_bridge {

// Generated from the .msg files (CMakeLists.txt): "pkg/Name" -> text.
const std::map<std::string, std::string>& embedded_definitions();

namespace {

const std::set<std::string>& primitives() {
  static const std::set<std::string> names = {"bool",   "byte",    "char",    "int8",   "uint8",
                                              "int16",  "uint16",  "int32",   "uint32", "int64",
                                              "uint64", "float32", "float64", "string", "wstring"};
  return names;
}

std::string short_name(const std::string& type) {
  const auto msg = type.find("/msg/");
  return msg == std::string::npos ? type : type.substr(0, msg) + "/" + type.substr(msg + 5);
}

// The complex types a .msg text uses, as pkg/Name, in order of appearance.
std::vector<std::string> uses(const std::string& text, const std::string& package) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string type;
    if (!(words >> type) || line.find('=') != std::string::npos) continue;
    type = type.substr(0, type.find('['));
    type = type.substr(0, type.find("<="));
    if (primitives().count(type) != 0 || type.rfind("string<", 0) == 0) continue;
    out.push_back(type.find('/') != std::string::npos ? short_name(type) : package + "/" + type);
  }
  return out;
}

Expected<std::string> definition(const std::string& type) {
  const auto& all = embedded_definitions();
  const auto it = all.find(type);
  if (it == all.end()) return error(StatusCode::kNotFound, "no ROS 2 message definition of '" + type + "'");
  return it->second;
}

// Depth-first, each used type once, in first-use order.
Status collect(const std::string& type, std::set<std::string>& seen, std::vector<std::string>& order) {
  auto text = definition(type);
  if (!text) return text.status();
  for (const std::string& used : uses(*text, type.substr(0, type.find('/')))) {
    if (!seen.insert(used).second) continue;
    order.push_back(used);
    USVT_RETURN_IF_ERROR(collect(used, seen, order));
  }
  return Status::ok();
}

}  // namespace

Expected<std::string> ros2msg_schema(const std::string& type) {
  const std::string name = short_name(type);
  std::set<std::string> seen = {name};
  std::vector<std::string> order;
  USVT_RETURN_IF_ERROR(collect(name, seen, order));
  std::string out = *definition(name);
  for (const std::string& used : order) {
    out += "\n" + std::string(80, '=') + "\nMSG: " + used + "\n" + *definition(used);
  }
  return out;
}

}  // namespace usvt::ros2_bridge
