#include "ws_server.hpp"

#include <algorithm>
#include <array>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>
#include <deque>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "usvt/common/log.hpp"
#include "usvt/foxglove/json.hpp"

namespace usvt::foxglove {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kMessageDataOpcode = 0x01;
constexpr std::size_t kMessageHeaderSize = 13;      // opcode, uint32 subscription id, uint64 timestamp
constexpr std::size_t kMaxPendingPublishes = 4096;  // publish() calls not yet handled by the server thread

struct Frame {
  std::array<std::uint8_t, kMessageHeaderSize> header{};
  std::shared_ptr<const std::string> payload;
  bool binary = false;  // messageData (header + payload); else a JSON text frame (payload only)
  std::uint32_t subscription = 0;
  [[nodiscard]] std::size_t size() const { return payload->size() + (binary ? kMessageHeaderSize : 0); }
};

Frame message_frame(std::uint32_t subscription, std::uint64_t timestamp_ns,
                    std::shared_ptr<const std::string> payload) {
  Frame f;
  f.binary = true;
  f.subscription = subscription;
  f.header[0] = kMessageDataOpcode;
  for (std::size_t i = 0; i < 4; ++i)
    f.header[1 + i] = static_cast<std::uint8_t>((subscription >> (8 * i)) & 0xffu);
  for (std::size_t i = 0; i < 8; ++i)
    f.header[5 + i] = static_cast<std::uint8_t>((timestamp_ns >> (8 * i)) & 0xffu);
  f.payload = std::move(payload);
  return f;
}

Frame text_frame(std::string text) {
  Frame f;
  f.payload = std::make_shared<const std::string>(std::move(text));
  return f;
}

std::string server_info(const std::string& name, const std::string& session_id) {
  JsonWriter w;
  w.begin_object();
  w.key("op").value("serverInfo").key("name").value(name);
  w.key("capabilities").begin_array().end_array();
  w.key("supportedEncodings").begin_array().end_array();
  w.key("metadata").begin_object().end_object();
  w.key("sessionId").value(session_id);
  w.end_object();
  return w.take();
}

std::string advertise(const std::vector<AdvertisedChannel>& channels) {
  JsonWriter w;
  w.begin_object();
  w.key("op").value("advertise").key("channels").begin_array();
  for (const AdvertisedChannel& c : channels) {
    w.begin_object();
    w.key("id").value(static_cast<std::uint64_t>(c.id)).key("topic").value(c.topic);
    w.key("encoding").value(c.encoding).key("schemaName").value(c.schema_name);
    w.key("schema").value(c.schema).key("schemaEncoding").value(c.schema_encoding);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return w.take();
}

// {"op":"status","level":L,"message":...}: level 0 info, 1 warning, 2 error.
std::string status_message(int level, const std::string& message) {
  JsonWriter w;
  w.begin_object().key("op").value("status").key("level").value(level).key("message").value(message);
  w.end_object();
  return w.take();
}

struct Counters {
  std::atomic<std::uint64_t> clients{0}, accepted{0}, sent{0}, dropped{0}, bad_requests{0};
};

// One client connection; every member is used on the server thread only.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, const WsServerOptions& options, const std::vector<AdvertisedChannel>& channels,
          Counters& counters, std::uint64_t number)
      : ws_(std::move(socket)),
        options_(options),
        channels_(channels),
        counters_(counters),
        number_(number) {}

  void start() {
    http::async_read(
        ws_.next_layer(), buffer_, request_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
  }

  // Queues a message for the subscriptions of this client to `channel_id`.
  void deliver(std::uint32_t channel_id, std::uint64_t timestamp_ns,
               const std::shared_ptr<const std::string>& payload) {
    if (!open_) return;
    for (const auto& [subscription, channel] : subscriptions_)
      if (channel == channel_id) enqueue(message_frame(subscription, timestamp_ns, payload));
  }
  // Advertises a channel added after this client connected.
  void advertise_one(const AdvertisedChannel& channel) {
    if (open_) enqueue(text_frame(advertise({channel})));
  }
  [[nodiscard]] bool closed() const { return closed_; }
  void close() {
    if (!open_) return;
    open_ = false;
    ws_.async_close(websocket::close_code::going_away, [self = shared_from_this()](beast::error_code) {});
  }

 private:
  void on_request(beast::error_code ec) {
    if (ec) return finish("reading the upgrade request: " + ec.message());
    const auto offered = request_[http::field::sec_websocket_protocol];
    if (!websocket::is_upgrade(request_) || offered.find(kSubprotocol) == beast::string_view::npos) {
      counters_.bad_requests.fetch_add(1, std::memory_order_relaxed);
      beast::error_code ignored;
      ws_.next_layer().socket().shutdown(tcp::socket::shutdown_both, ignored);
      ws_.next_layer().close();
      return finish("refused: not a WebSocket upgrade offering " + std::string(kSubprotocol));
    }
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    const std::string name = options_.name;
    ws_.set_option(websocket::stream_base::decorator([name](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, kSubprotocol);
      res.set(http::field::server, name);
    }));
    ws_.async_accept(request_, [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
  }

  void on_accept(beast::error_code ec) {
    if (ec) return finish("WebSocket handshake: " + ec.message());
    open_ = true;
    counters_.clients.fetch_add(1, std::memory_order_relaxed);
    counted_ = true;
    log::get().info("client {} connected", number_);
    enqueue(text_frame(server_info(options_.name, "usvt-" + std::to_string(number_))));
    enqueue(text_frame(advertise(channels_)));
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->finish(ec == websocket::error::closed ? "" : "read: " + ec.message());
      self->handle(beast::buffers_to_string(self->buffer_.data()));
      self->buffer_.consume(self->buffer_.size());
      self->read();
    });
  }

  void handle(const std::string& text) {
    namespace pt = boost::property_tree;
    pt::ptree msg;
    try {
      std::istringstream in(text);
      pt::read_json(in, msg);
      const std::string op = msg.get<std::string>("op");
      if (op == "subscribe") {
        for (const auto& child : msg.get_child("subscriptions"))
          subscribe(child.second.get<std::uint32_t>("id"), child.second.get<std::uint32_t>("channelId"));
      } else if (op == "unsubscribe") {
        for (const auto& child : msg.get_child("subscriptionIds"))
          subscriptions_.erase(child.second.get_value<std::uint32_t>());
      } else {
        refuse("unsupported op '" + op + "'");
      }
    } catch (const std::exception& e) {
      refuse(std::string("bad client message: ") + e.what());
    }
  }

  void subscribe(std::uint32_t subscription, std::uint32_t channel) {
    bool known = false;
    for (const AdvertisedChannel& c : channels_)
      known = known || c.id == channel;
    if (!known) return refuse("subscribe: no channel " + std::to_string(channel));
    subscriptions_[subscription] = channel;
  }

  void refuse(const std::string& why) {
    counters_.bad_requests.fetch_add(1, std::memory_order_relaxed);
    log::get().warn("client {}: {}", number_, why);
    enqueue(text_frame(status_message(2, why)));
  }

  // Bounded: past queue_frames or queue_bytes, queued message frames (never the one being written) are
  // dropped: the oldest of the new frame's own subscription first, so one busy channel (camera images) does
  // not push out the others, else the oldest message frame. Control messages are kept.
  void enqueue(Frame frame) {
    const std::uint32_t subscription = frame.subscription;
    const bool binary = frame.binary;
    queued_bytes_ += frame.size();
    queue_.push_back(std::move(frame));
    while (queue_.size() > 1 &&
           (queue_.size() > options_.queue_frames || queued_bytes_ > options_.queue_bytes)) {
      const auto first = queue_.begin() + 1;
      const auto last = queue_.end() - 1;  // the new frame
      auto victim =
          binary ? std::find_if(first, last,
                                [&](const Frame& f) { return f.binary && f.subscription == subscription; })
                 : last;
      if (victim == last) victim = std::find_if(first, queue_.end(), [](const Frame& f) { return f.binary; });
      if (victim == queue_.end()) break;  // only control messages queued: keep them
      queued_bytes_ -= victim->size();
      queue_.erase(victim);
      ++dropped_;
      counters_.dropped.fetch_add(1, std::memory_order_relaxed);
    }
    if (!writing_ && !queue_.empty()) write();
  }

  void write() {
    writing_ = true;
    const Frame& f = queue_.front();
    ws_.binary(f.binary);
    const std::array<net::const_buffer, 2> buffers = {
        net::buffer(f.header.data(), f.binary ? kMessageHeaderSize : 0), net::buffer(*f.payload)};
    ws_.async_write(buffers, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->finish("write: " + ec.message());
      if (self->queue_.front().binary) self->counters_.sent.fetch_add(1, std::memory_order_relaxed);
      self->queued_bytes_ -= self->queue_.front().size();
      self->queue_.pop_front();
      self->writing_ = false;
      if (!self->queue_.empty()) self->write();
    });
  }

  void finish(const std::string& why) {
    if (closed_) return;
    closed_ = true;
    open_ = false;
    if (counted_) counters_.clients.fetch_sub(1, std::memory_order_relaxed);
    if (!why.empty()) log::get().info("client {}: {}", number_, why);
    log::get().info("client {} disconnected ({} message frames dropped from its queue)", number_, dropped_);
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  const WsServerOptions& options_;
  const std::vector<AdvertisedChannel>& channels_;
  Counters& counters_;
  std::uint64_t number_;
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  std::deque<Frame> queue_;
  std::size_t queued_bytes_ = 0;
  std::uint64_t dropped_ = 0;
  bool open_ = false;
  bool closed_ = false;
  bool writing_ = false;  // an async_write of queue_.front() is in flight
  bool counted_ = false;
};

}  // namespace

struct WsServer::Impl {
  WsServerOptions options;
  std::vector<AdvertisedChannel> channels;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::vector<std::shared_ptr<Session>> sessions;  // server thread only
  Counters counters;
  std::atomic<std::size_t> pending{0};
  std::uint64_t next_client = 1;
  net::steady_timer stop_timer{ioc};
  std::thread thread;
  std::once_flag stopped;

  void accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) {
        if (ec != net::error::operation_aborted) log::get().warn("accept: {}", ec.message());
        if (!acceptor.is_open()) return;
      } else {
        counters.accepted.fetch_add(1, std::memory_order_relaxed);
        auto s = std::make_shared<Session>(std::move(socket), options, channels, counters, next_client++);
        sessions.push_back(s);
        s->start();
      }
      accept();
    });
  }

  void deliver(std::uint32_t channel, std::uint64_t timestamp_ns,
               const std::shared_ptr<const std::string>& p) {
    sessions.erase(
        std::remove_if(sessions.begin(), sessions.end(), [](const auto& s) { return s->closed(); }),
        sessions.end());
    for (const auto& s : sessions)
      s->deliver(channel, timestamp_ns, p);
  }
};

Expected<std::unique_ptr<WsServer>> WsServer::start(const WsServerOptions& options,
                                                    std::vector<AdvertisedChannel> channels) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->channels = std::move(channels);
  beast::error_code ec;
  const auto address = net::ip::make_address(options.address, ec);
  if (ec)
    return error(StatusCode::kInvalidArgument, "bad --address '" + options.address + "': " + ec.message());
  const tcp::endpoint endpoint(address, options.port);
  impl->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(endpoint, ec);
  if (!ec) impl->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    return error(StatusCode::kIoError, "cannot listen on " + options.address + ":" +
                                           std::to_string(options.port) + ": " + ec.message());
  impl->accept();
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->ioc.run(); });
  return std::unique_ptr<WsServer>(new WsServer(std::move(impl)));
}

WsServer::WsServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

WsServer::~WsServer() {
  stop();
}

void WsServer::publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, std::string payload) {
  if (impl_->pending.load(std::memory_order_relaxed) >= kMaxPendingPublishes) {
    impl_->counters.dropped.fetch_add(1, std::memory_order_relaxed);  // the server thread is behind
    return;
  }
  impl_->pending.fetch_add(1, std::memory_order_relaxed);
  auto shared = std::make_shared<const std::string>(std::move(payload));
  Impl* impl = impl_.get();
  net::post(impl->ioc, [impl, channel_id, timestamp_ns, shared] {
    impl->pending.fetch_sub(1, std::memory_order_relaxed);
    impl->deliver(channel_id, timestamp_ns, shared);
  });
}

void WsServer::add_channel(AdvertisedChannel channel) {
  Impl* impl = impl_.get();
  net::post(impl->ioc, [impl, c = std::move(channel)] {
    impl->channels.push_back(c);
    for (const auto& s : impl->sessions)
      s->advertise_one(c);
  });
}

std::uint16_t WsServer::port() const {
  beast::error_code ec;
  const auto endpoint = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : endpoint.port();
}

WsServerStats WsServer::stats() const {
  const Counters& c = impl_->counters;
  return {c.clients.load(), c.accepted.load(), c.sent.load(), c.dropped.load(), c.bad_requests.load()};
}

void WsServer::stop() {
  std::call_once(impl_->stopped, [this] {
    Impl* impl = impl_.get();
    net::post(impl->ioc, [impl] {
      beast::error_code ec;
      impl->acceptor.close(ec);
      for (const auto& s : impl->sessions)
        s->close();
      // Closing handshakes get a moment; a client that reads nothing does not hold the stop.
      impl->stop_timer.expires_after(std::chrono::seconds(2));
      impl->stop_timer.async_wait([impl](beast::error_code) { impl->ioc.stop(); });
    });
    impl->thread.join();
  });
}

}  // namespace usvt::foxglove
