#include "usvt/common/config.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace usvt::config {

namespace {

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(key);
  while (std::getline(in, part, '.'))
    parts.push_back(part);
  return parts;
}

void collect_leaves(const YAML::Node& node, const std::string& prefix,
                    std::vector<std::pair<std::string, int>>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string name = kv.first.as<std::string>();
      const std::string path = prefix.empty() ? name : prefix + "." + name;
      if (kv.second.IsMap() && kv.second.size() > 0) {
        collect_leaves(kv.second, path, out);
      } else {
        out.emplace_back(path, kv.first.Mark().line + 1);
      }
    }
  }
}

template <typename T>
const char* type_name();
template <>
const char* type_name<bool>() {
  return "bool";
}
template <>
const char* type_name<int>() {
  return "integer";
}
template <>
const char* type_name<unsigned>() {
  return "unsigned integer";
}
template <>
const char* type_name<long>() {
  return "integer";
}
template <>
const char* type_name<unsigned long>() {
  return "unsigned integer";
}
template <>
const char* type_name<long long>() {
  return "integer";
}
template <>
const char* type_name<unsigned long long>() {
  return "unsigned integer";
}
template <>
const char* type_name<double>() {
  return "number";
}
template <>
const char* type_name<float>() {
  return "number";
}
template <>
const char* type_name<std::string>() {
  return "string";
}
template <>
const char* type_name<std::vector<double>>() {
  return "list of numbers";
}
template <>
const char* type_name<std::vector<int>>() {
  return "list of integers";
}
template <>
const char* type_name<std::vector<std::string>>() {
  return "list of strings";
}

}  // namespace

struct ConfigReader::Impl {
  std::string source;
  YAML::Node root;
  YAML::Node effective;
  std::set<std::string> consumed;
  std::vector<std::string> accepted_prefixes;
  std::vector<std::string> errors;

  // Follows the dotted path; returns an undefined node if any part is missing. The nodes are the file's own
  // (read through const access, so nothing is inserted), so their marks give the key's line.
  [[nodiscard]] YAML::Node find(const std::string& key) const {
    YAML::Node node;
    node.reset(root);
    for (const auto& part : split_key(key)) {
      if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
      const YAML::Node& current = node;
      YAML::Node child = current[part];
      if (!child.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
      node.reset(child);
    }
    return node;
  }

  template <typename T>
  void record_effective(const std::string& key, const T& value) {
    const auto parts = split_key(key);
    YAML::Node node = effective;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      if (!node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = node[parts[i]];
      node.reset(next);
    }
    node[parts.back()] = value;
  }

  std::string where(const YAML::Node& node) const {
    return source + ":" + std::to_string(node.Mark().line + 1);
  }

  template <typename T>
  bool convert(const std::string& key, const YAML::Node& node, T& out) {
    try {
      if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
        // yaml-cpp happily wraps "-1" into an unsigned: reject it.
        if (node.IsScalar() && !node.Scalar().empty() && node.Scalar()[0] == '-')
          throw YAML::BadConversion(node.Mark());
      }
      if constexpr (std::is_same_v<T, std::string>) {
        if (!node.IsScalar()) throw YAML::BadConversion(node.Mark());
      }
      out = node.as<T>();
      return true;
    } catch (const YAML::Exception&) {
      std::string shown =
          node.IsScalar() ? "'" + node.Scalar() + "'" : (node.IsSequence() ? "a list" : "a map");
      errors.push_back(where(node) + ": key '" + key + "' must be a " + type_name<T>() + ", got " + shown);
      return false;
    }
  }
};

ConfigReader::ConfigReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ConfigReader::ConfigReader(ConfigReader&&) noexcept = default;
ConfigReader& ConfigReader::operator=(ConfigReader&&) noexcept = default;
ConfigReader::~ConfigReader() = default;

Expected<ConfigReader> ConfigReader::from_string(const std::string& yaml_text, const std::string& source) {
  auto impl = std::make_unique<Impl>();
  impl->source = source;
  try {
    impl->root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    return error(StatusCode::kParseError,
                 source + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  if (impl->root.IsNull()) impl->root = YAML::Node(YAML::NodeType::Map);
  if (!impl->root.IsMap()) {
    return error(StatusCode::kParseError, source + ": the top level must be a map of keys");
  }
  impl->effective = YAML::Node(YAML::NodeType::Map);
  return ConfigReader(std::move(impl));
}

Expected<ConfigReader> ConfigReader::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return error(StatusCode::kNotFound, "cannot open configuration file '" + path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return from_string(buffer.str(), path);
}

bool ConfigReader::has(const std::string& key) const {
  return impl_->find(key).IsDefined();
}

template <typename T>
T ConfigReader::required(const std::string& key) {
  impl_->consumed.insert(key);
  const YAML::Node node = impl_->find(key);
  T value{};
  if (!node.IsDefined() || node.IsNull()) {
    impl_->errors.push_back(impl_->source + ": missing required key '" + key + "'");
    return value;
  }
  if (impl_->convert(key, node, value)) impl_->record_effective(key, value);
  return value;
}

template <typename T>
T ConfigReader::optional(const std::string& key, const T& fallback) {
  impl_->consumed.insert(key);
  const YAML::Node node = impl_->find(key);
  T value = fallback;
  if (node.IsDefined() && !node.IsNull()) {
    if (!impl_->convert(key, node, value)) value = fallback;
  }
  impl_->record_effective(key, value);
  return value;
}

void ConfigReader::reject(const std::string& key, const std::string& why) {
  const YAML::Node node = impl_->find(key);
  const std::string where = node.IsDefined() ? impl_->where(node) : impl_->source;
  impl_->errors.push_back(where + ": key '" + key + "' " + why);
}

void ConfigReader::accept_subtree(const std::string& key) {
  impl_->accepted_prefixes.push_back(key);
}

Status ConfigReader::finish() {
  std::vector<std::pair<std::string, int>> leaves;
  collect_leaves(impl_->root, "", leaves);
  for (const auto& [path, line] : leaves) {
    if (impl_->consumed.count(path) != 0) continue;
    bool accepted = false;
    for (const auto& prefix : impl_->accepted_prefixes) {
      if (path == prefix || path.rfind(prefix + ".", 0) == 0) accepted = true;
    }
    // A map whose children were asked for individually is fine; a key asked for as a map is too.
    for (const auto& used : impl_->consumed) {
      if (path.rfind(used + ".", 0) == 0) accepted = true;
    }
    if (!accepted)
      impl_->errors.push_back(impl_->source + ":" + std::to_string(line) + ": unknown key '" + path + "'");
  }
  if (impl_->errors.empty()) return Status::ok();
  std::string message;
  for (const auto& e : impl_->errors) {
    if (!message.empty()) message += "; ";
    message += e;
  }
  return error(StatusCode::kInvalidArgument, message);
}

std::string ConfigReader::effective_yaml() const {
  YAML::Emitter out;
  out << impl_->effective;
  return out.c_str();
}

const std::string& ConfigReader::source() const {
  return impl_->source;
}

const std::vector<std::string>& ConfigReader::problems() const {
  return impl_->errors;
}

Section::Section(ConfigReader& reader, std::string prefix)
    : reader_(reader), prefix_(std::move(prefix)), first_problem_(reader.problems().size()) {}

std::string Section::key(const std::string& name) const {
  return prefix_.empty() ? name : prefix_ + "." + name;
}

bool Section::ok() const {
  return reader_.problems().size() <= first_problem_;
}

Status Section::first_error() const {
  if (ok()) return Status::ok();
  return error(StatusCode::kInvalidArgument, reader_.problems()[first_problem_]);
}

Status Section::status() const {
  if (ok()) return Status::ok();
  const std::vector<std::string>& all = reader_.problems();
  std::string message;
  for (std::size_t i = first_problem_; i < all.size(); ++i)
    message += (message.empty() ? "" : "; ") + all[i];
  return error(StatusCode::kInvalidArgument, message);
}

#define USVT_CONFIG_INSTANTIATE(T)                          \
  template T ConfigReader::required<T>(const std::string&); \
  template T ConfigReader::optional<T>(const std::string&, const T&);
USVT_CONFIG_INSTANTIATE(bool)
USVT_CONFIG_INSTANTIATE(int)
USVT_CONFIG_INSTANTIATE(unsigned)
USVT_CONFIG_INSTANTIATE(long)
USVT_CONFIG_INSTANTIATE(unsigned long)
USVT_CONFIG_INSTANTIATE(long long)
USVT_CONFIG_INSTANTIATE(unsigned long long)
USVT_CONFIG_INSTANTIATE(double)
USVT_CONFIG_INSTANTIATE(float)
USVT_CONFIG_INSTANTIATE(std::string)
USVT_CONFIG_INSTANTIATE(std::vector<double>)
USVT_CONFIG_INSTANTIATE(std::vector<int>)
USVT_CONFIG_INSTANTIATE(std::vector<std::string>)
#undef USVT_CONFIG_INSTANTIATE

}  // namespace usvt::config
