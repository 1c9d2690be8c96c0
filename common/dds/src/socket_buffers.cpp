#include "usvt/dds/socket_buffers.hpp"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace usvt::dds {

namespace {

std::optional<std::uint64_t> parse_size(const std::string& text) {
  std::size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
    ++i;
  std::size_t digits = i;
  while (digits < text.size() &&
         (std::isdigit(static_cast<unsigned char>(text[digits])) || text[digits] == '.'))
    ++digits;
  if (digits == i) return std::nullopt;
  const double value = std::strtod(text.substr(i, digits - i).c_str(), nullptr);
  std::string unit = text.substr(digits);
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.back())))
    unit.pop_back();
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.front())))
    unit.erase(unit.begin());
  double scale = 1;
  if (unit.empty() || unit == "B") {
    scale = 1;
  } else if (unit == "kB" || unit == "KiB" || unit == "KB") {
    scale = 1024.0;
  } else if (unit == "MB" || unit == "MiB") {
    scale = 1024.0 * 1024.0;
  } else if (unit == "GB" || unit == "GiB") {
    scale = 1024.0 * 1024.0 * 1024.0;
  } else {
    return std::nullopt;
  }
  return static_cast<std::uint64_t>(value * scale);
}

// The min (else max) attribute of the first <name .../> element.
std::optional<std::uint64_t> element_size(const std::string& xml, const std::string& name) {
  const std::size_t at = xml.find("<" + name);
  if (at == std::string::npos) return std::nullopt;
  const std::size_t end = xml.find('>', at);
  const std::string element = xml.substr(at, end == std::string::npos ? std::string::npos : end - at);
  for (const char* attribute : {"min=\"", "max=\""}) {
    const std::size_t a = element.find(attribute);
    if (a == std::string::npos) continue;
    const std::size_t start = a + std::string(attribute).size();
    const std::size_t close = element.find('"', start);
    if (close == std::string::npos) continue;
    if (auto size = parse_size(element.substr(start, close - start))) return size;
  }
  return std::nullopt;
}

std::string mib(std::uint64_t bytes) {
  std::ostringstream out;
  out.precision(3);
  out << static_cast<double>(bytes) / (1024.0 * 1024.0) << " MiB";
  return out.str();
}

}  // namespace

SocketBufferRequest parse_socket_buffer_request(const std::string& xml) {
  return {element_size(xml, "SocketReceiveBufferSize"), element_size(xml, "SocketSendBufferSize")};
}

std::vector<std::string> socket_buffer_warnings(const SocketBufferRequest& request, std::uint64_t rmem_max,
                                                std::uint64_t wmem_max, const std::string& config_name) {
  std::vector<std::string> warnings;
  const auto check = [&](const std::optional<std::uint64_t>& wanted, std::uint64_t limit, const char* element,
                         const char* sysctl) {
    if (!wanted || *wanted <= limit) return;
    warnings.push_back(
        config_name + " asks for " + element + " " + mib(*wanted) + " but " + sysctl + " is " + mib(limit) +
        ": the kernel caps the socket buffer and large samples (camera images) can be "
        "dropped. Set it: sysctl -w " +
        sysctl + "=" + std::to_string(*wanted) + " (deploy/sysctl/90-usvt.conf makes it permanent)");
  };
  check(request.receive_bytes, rmem_max, "SocketReceiveBufferSize", "net.core.rmem_max");
  check(request.send_bytes, wmem_max, "SocketSendBufferSize", "net.core.wmem_max");
  return warnings;
}

std::string cyclone_config_text(const std::string& config) {
  std::string source = config;
  if (source.empty()) {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    if (uri == nullptr) return {};
    source = uri;
  }
  if (source.find('<') != std::string::npos) return source;  // XML text
  if (source.rfind("file://", 0) == 0) source = source.substr(7);
  std::ifstream in(source);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::optional<std::uint64_t> read_proc_uint(const std::string& path) {
  std::ifstream in(path);
  std::uint64_t value = 0;
  if (!(in >> value)) return std::nullopt;
  return value;
}

}  // namespace usvt::dds
