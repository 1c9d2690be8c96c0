#pragma once
// A Foxglove WebSocket server (subprotocol foxglove.websocket.v1) on Boost.Beast: serverInfo and advertise
// on connect, subscribe/unsubscribe from clients, binary messageData frames (opcode 0x01, uint32 subscription
// id, uint64 timestamp [ns], payload; little endian). Each client has a bounded queue: when a client reads
// too slowly its oldest queued message frames are dropped (counted), so a slow viewer never blocks publish().

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::foxglove {

struct AdvertisedChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "json"
  std::string schema_name;      // "foxglove.CompressedImage"
  std::string schema;           // the JSON Schema text
  std::string schema_encoding;  // "jsonschema"
};

struct WsServerOptions {
  std::string address = "127.0.0.1";
  std::uint16_t port = 8765;                     // 0: any free port (see WsServer::port)
  std::size_t queue_frames = 64;                 // per client
  std::size_t queue_bytes = 32u * 1024u * 1024;  // per client
  std::string name = "usvt-foxglove";
};

struct WsServerStats {
  std::uint64_t clients = 0;       // connected now
  std::uint64_t accepted = 0;      // connections since start
  std::uint64_t sent = 0;          // message frames written
  std::uint64_t dropped = 0;       // message frames dropped from full client queues
  std::uint64_t bad_requests = 0;  // client messages refused (bad JSON, unknown op or channel)
};

class WsServer {
 public:
  // Listens and serves on a thread of its own. kIoError when the address cannot be bound.
  static Expected<std::unique_ptr<WsServer>> start(const WsServerOptions& options,
                                                   std::vector<AdvertisedChannel> channels);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  // Advertises one more channel to every client (and to those connecting later). Thread-safe.
  void add_channel(AdvertisedChannel channel);
  // Queues `payload` for every client subscribed to `channel_id`; never blocks. Thread-safe.
  void publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, std::string payload);
  [[nodiscard]] std::uint16_t port() const;
  [[nodiscard]] WsServerStats stats() const;
  // Closes every connection and stops the thread (also done by the destructor).
  void stop();

  struct Impl;

 private:
  explicit WsServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace usvt::foxglove
