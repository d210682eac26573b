// The Foxglove WebSocket server (foxglove.websocket.v1, https://github.com/foxglove/ws-protocol
// docs/spec.md) on WebSocket++ and standalone Asio. Everything that touches a connection runs
// on the server's thread; the drive's thread only queues messages (publish).

#include "colav/sim/foxglove_server.hpp"

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include <nlohmann/json.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace colav::sim {
namespace {

using nlohmann::json;
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kMessageData = 0x01;  // server binary opcodes
constexpr std::uint8_t kTime = 0x02;
constexpr std::uint8_t kClientMessageData = 0x01;  // client binary opcode

void putLe(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

struct ClientChannel {
  std::string topic, schema_name;
};
struct Client {
  std::map<std::uint32_t, std::uint16_t> subscriptions;  ///< subscription id -> channel
  std::map<std::uint32_t, ClientChannel> advertised;     ///< the client's channels (clientPublish)
};

struct Item {
  std::uint16_t channel = 0;
  std::uint64_t t = 0;
  std::string data;
};

}  // namespace

struct FoxgloveServer::Impl {
  asio::io_context io;
  WsServer ws;
  std::thread thread;
  std::vector<LiveChannel> channels;
  std::string name;
  std::uint64_t stamp_zero_unix_ns = 0;
  std::uint16_t port = 0;
  ClientMessageHandler on_client_message;

  // The server's thread only:
  std::map<Handle, Client, std::owner_less<Handle>> clients;
  std::map<std::uint16_t, Item> last;  ///< each channel's latest message, for a new subscriber

  // Between the threads:
  std::mutex mutex;
  std::deque<Item> queue;
  bool drain_posted = false;
  std::atomic<std::uint64_t> dropped_queued{0}, dropped_slow{0}, sent{0}, peak_backlog{0};
  std::atomic<std::size_t> open_clients{0};

  /// Sends `payload` to `h` unless the bytes waiting for that client are past
  /// kClientBacklogBytes (a client that does not read): then it is dropped, and counted when
  /// `count`. False when not sent.
  bool sendBounded(Handle h, const std::string& payload, websocketpp::frame::opcode::value op,
                   bool count) {
    std::error_code ec;
    const WsServer::connection_ptr con = ws.get_con_from_hdl(h, ec);
    if (ec) return false;
    if (con->get_buffered_amount() > kClientBacklogBytes) {
      if (count) ++dropped_slow;
      return false;
    }
    ec = con->send(payload, op);
    const std::uint64_t backlog = con->get_buffered_amount();
    if (backlog > peak_backlog) peak_backlog = backlog;  // this thread is the only writer
    return !ec;
  }

  void status(Handle h, int level, const std::string& message) {
    (void)sendBounded(h, json{{"op", "status"}, {"level", level}, {"message", message}}.dump(),
                      websocketpp::frame::opcode::text, false);
  }

  void onOpen(Handle h) {
    clients[h];
    open_clients = clients.size();
    json info{{"op", "serverInfo"},
              {"name", name},
              {"capabilities",
               on_client_message ? json::array({"time", "clientPublish"}) : json::array({"time"})},
              {"supportedEncodings", on_client_message ? json::array({"json"}) : json::array()},
              {"metadata", {{"stamp_zero_unix_ns", std::to_string(stamp_zero_unix_ns)}}}};
    json list = json::array();
    for (const LiveChannel& c : channels) {
      list.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", "json"},
                      {"schemaName", c.schema_name}, {"schema", c.schema},
                      {"schemaEncoding", "jsonschema"}});
    }
    std::error_code ec;
    ws.send(h, info.dump(), websocketpp::frame::opcode::text, ec);
    if (!ec)
      ws.send(h, json{{"op", "advertise"}, {"channels", list}}.dump(),
              websocketpp::frame::opcode::text, ec);
  }

  void onClose(Handle h) {
    clients.erase(h);
    open_clients = clients.size();
  }

  bool known(std::uint16_t channel) const {
    for (const LiveChannel& c : channels) {
      if (c.id == channel) return true;
    }
    return false;
  }

  void onMessage(Handle h, const WsServer::message_ptr& m) {
    const auto it = clients.find(h);
    if (it == clients.end()) return;
    if (m->get_opcode() != websocketpp::frame::opcode::text) {
      const std::string& b = m->get_payload();
      if (!on_client_message) {
        status(h, 2, "this server takes no client messages (no clientPublish)");
        return;
      }
      if (b.size() < 5 || static_cast<std::uint8_t>(b[0]) != kClientMessageData) {
        status(h, 2, "a binary message that is no client message data");
        return;
      }
      std::uint32_t id = 0;
      for (int i = 0; i < 4; ++i)
        id |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(b[1 + i])) << (8 * i);
      const auto c = it->second.advertised.find(id);
      if (c == it->second.advertised.end()) {
        status(h, 2, "client message data on channel " + std::to_string(id) + ", never advertised");
        return;
      }
      on_client_message(c->second.topic, c->second.schema_name, b.substr(5));
      return;
    }
    const json j = json::parse(m->get_payload(), nullptr, false);
    if (!j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      status(h, 2, "not a JSON object with an op");
      return;
    }
    const std::string op = j["op"].get<std::string>();
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const json& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s["id"].is_number_unsigned() ||
            !s.contains("channelId") || !s["channelId"].is_number_unsigned() ||
            !known(static_cast<std::uint16_t>(s["channelId"].get<std::uint64_t>())) ||
            s["channelId"].get<std::uint64_t>() > 0xffff) {
          status(h, 2, "subscribe: bad subscription " + s.dump());
          continue;
        }
        const auto id = static_cast<std::uint32_t>(s["id"].get<std::uint64_t>());
        const auto channel = static_cast<std::uint16_t>(s["channelId"].get<std::uint64_t>());
        it->second.subscriptions[id] = channel;
        // The latest message at once: the scenario, parameters and laser geometry are written
        // only when they change, and a late subscriber still gets them.
        if (const auto l = last.find(channel); l != last.end()) send(h, id, l->second);
      }
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") &&
               j["subscriptionIds"].is_array()) {
      for (const json& id : j["subscriptionIds"]) {
        if (id.is_number_unsigned())
          it->second.subscriptions.erase(static_cast<std::uint32_t>(id.get<std::uint64_t>()));
      }
    } else if (op == "advertise" && on_client_message && j.contains("channels") &&
               j["channels"].is_array()) {
      for (const json& c : j["channels"]) {
        if (!c.is_object() || !c.contains("id") || !c["id"].is_number_unsigned() ||
            !c.contains("topic") || !c["topic"].is_string() || !c.contains("encoding") ||
            c["encoding"] != "json") {
          status(h, 2, "advertise: a channel without id and topic, or not JSON: " + c.dump());
          continue;
        }
        const std::string schema_name = c.contains("schemaName") && c["schemaName"].is_string()
                                            ? c["schemaName"].get<std::string>()
                                            : "";
        it->second.advertised[static_cast<std::uint32_t>(c["id"].get<std::uint64_t>())] = {
            c["topic"].get<std::string>(), schema_name};
      }
    } else if (op == "unadvertise" && j.contains("channelIds") && j["channelIds"].is_array()) {
      for (const json& id : j["channelIds"]) {
        if (id.is_number_unsigned())
          it->second.advertised.erase(static_cast<std::uint32_t>(id.get<std::uint64_t>()));
      }
    } else {
      status(h, 1, "unsupported operation: " + op);
    }
  }

  void send(Handle h, std::uint32_t subscription, const Item& item) {
    std::string frame;
    frame.reserve(13 + item.data.size());
    frame.push_back(static_cast<char>(kMessageData));
    putLe(frame, subscription, 4);
    putLe(frame, item.t, 8);
    frame += item.data;
    if (sendBounded(h, frame, websocketpp::frame::opcode::binary, true)) ++sent;
  }

  void drain() {
    std::deque<Item> items;
    {
      std::lock_guard<std::mutex> lock(mutex);
      items.swap(queue);
      drain_posted = false;
    }
    if (items.empty()) return;
    std::uint64_t latest = 0;
    for (Item& item : items) {
      latest = std::max(latest, item.t);
      for (auto& [h, client] : clients) {
        for (const auto& [id, channel] : client.subscriptions) {
          if (channel == item.channel) send(h, id, item);
        }
      }
      last[item.channel] = std::move(item);
    }
    std::string time;
    time.push_back(static_cast<char>(kTime));
    putLe(time, latest, 8);
    for (auto& entry : clients) {
      (void)sendBounded(entry.first, time, websocketpp::frame::opcode::binary, false);
    }
  }

  void closeAll() {
    std::error_code ec;
    ws.stop_listening(ec);
    for (auto& entry : clients) {
      ws.close(entry.first, websocketpp::close::status::going_away, "the drive ended", ec);
    }
  }
};

FoxgloveServer::FoxgloveServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<FoxgloveServer>> FoxgloveServer::start(
    const std::string& host, std::uint16_t port, std::vector<LiveChannel> channels,
    const std::string& name, std::uint64_t stamp_zero_unix_ns,
    ClientMessageHandler on_client_message) {
  auto impl = std::make_unique<Impl>();
  Impl* s = impl.get();
  s->channels = std::move(channels);
  s->name = name;
  s->stamp_zero_unix_ns = stamp_zero_unix_ns;
  s->on_client_message = std::move(on_client_message);
  s->ws.clear_access_channels(websocketpp::log::alevel::all);
  s->ws.clear_error_channels(websocketpp::log::elevel::all);
  std::error_code ec;
  s->ws.init_asio(&s->io, ec);
  if (!ec) s->ws.set_reuse_addr(true);
  s->ws.set_validate_handler([s](Handle h) {
    std::error_code e;
    const WsServer::connection_ptr con = s->ws.get_con_from_hdl(h, e);
    if (e) return false;
    for (const std::string& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(p, e);
        return !e;
      }
    }
    return false;  // a client of another protocol: refused in the handshake
  });
  s->ws.set_open_handler([s](Handle h) { s->onOpen(h); });
  s->ws.set_close_handler([s](Handle h) { s->onClose(h); });
  s->ws.set_fail_handler([s](Handle h) { s->onClose(h); });
  s->ws.set_message_handler([s](Handle h, WsServer::message_ptr m) { s->onMessage(h, m); });
  const std::string where = "the Foxglove WebSocket server on " + host + ":" + std::to_string(port);
  try {  // WebSocket++'s resolver throws for a host it cannot resolve, whatever `ec`
    if (!ec) s->ws.listen(host, std::to_string(port), ec);
  } catch (const std::exception& e) {
    return Error{where + ": " + e.what()};
  }
  if (!ec) s->ws.start_accept(ec);
  if (ec) return Error{where + ": " + ec.message()};
  const auto local = s->ws.get_local_endpoint(ec);
  if (ec) return Error{where + ": " + ec.message()};
  s->port = local.port();
  s->thread = std::thread([s] {
    try {
      s->io.run();
    } catch (const std::exception&) {
      // A connection's failure ends it, not the drive; the drive goes on unserved.
    }
  });
  return std::unique_ptr<FoxgloveServer>(new FoxgloveServer(std::move(impl)));
}

FoxgloveServer::~FoxgloveServer() {
  Impl* s = impl_.get();
  asio::post(s->io, [s] { s->drain(); s->closeAll(); });
  // The closing handshakes, a second at most; then the thread stops whatever is left.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (s->open_clients > 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  s->io.stop();
  if (s->thread.joinable()) s->thread.join();
}

void FoxgloveServer::publish(std::uint16_t channel, std::uint64_t log_time_ns,
                             const std::string& json) {
  Impl* s = impl_.get();
  std::lock_guard<std::mutex> lock(s->mutex);
  if (s->queue.size() >= kQueueLength) {
    s->queue.pop_front();
    ++s->dropped_queued;
  }
  s->queue.push_back({channel, log_time_ns, json});
  if (!s->drain_posted) {
    s->drain_posted = true;
    asio::post(s->io, [s] { s->drain(); });
  }
}

std::uint16_t FoxgloveServer::port() const { return impl_->port; }
std::uint64_t FoxgloveServer::droppedQueued() const { return impl_->dropped_queued; }
std::uint64_t FoxgloveServer::droppedSlowClient() const { return impl_->dropped_slow; }
std::uint64_t FoxgloveServer::sent() const { return impl_->sent; }
std::uint64_t FoxgloveServer::peakClientBacklogBytes() const { return impl_->peak_backlog; }

}  // namespace colav::sim
