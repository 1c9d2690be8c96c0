#pragma once
// Start-up check: the socket buffer sizes a Cyclone configuration asks for against the kernel's limits
// (net.core.rmem_max / wmem_max). A request above the limit is silently capped by the kernel, and large
// samples (camera images, fragmented) are then dropped under load.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace usvt::dds {

struct SocketBufferRequest {
  std::optional<std::uint64_t> receive_bytes;  // <SocketReceiveBufferSize min="..."/>
  std::optional<std::uint64_t> send_bytes;     // <SocketSendBufferSize min="..."/>
};

// Parses the two elements' min (or max) attribute from Cyclone XML text; sizes with units B, kB/KiB, MB/MiB,
// GB/GiB (all binary, as Cyclone reads them). "default" or absent: not set.
SocketBufferRequest parse_socket_buffer_request(const std::string& xml);

// Warnings (empty when fine), each naming the sysctl to set and the file that sets it.
std::vector<std::string> socket_buffer_warnings(const SocketBufferRequest& request, std::uint64_t rmem_max,
                                                std::uint64_t wmem_max, const std::string& config_name);

// The Cyclone XML a process will use: a file path or file:// URI or XML text (empty: $CYCLONEDDS_URI).
std::string cyclone_config_text(const std::string& config);
// Reads a /proc/sys value; nullopt when unreadable (e.g. not Linux).
std::optional<std::uint64_t> read_proc_uint(const std::string& path);

}  // namespace usvt::dds
