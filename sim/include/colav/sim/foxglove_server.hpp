#pragma once

// A live view of a drive over the Foxglove WebSocket protocol (foxglove.websocket.v1, the
// protocol of the "Foxglove WebSocket" connection of Foxglove and Lichtblick): the channels a
// recording has, advertised with their JSON schemas, and their messages as the drive makes them,
// with the drive's time. On WebSocket++ (Debian's libwebsocketpp-dev, standalone Asio), on a
// thread of its own.
//
// The protocol has no authentication: whoever can reach the port sees everything the drive
// publishes. It listens on 127.0.0.1 unless told otherwise.
//
// This header is C++17 (WebSocket++ 0.8.2 does not compile as C++20; its code is in a target of
// its own).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "colav/core/result.hpp"

namespace colav::sim {

/// A channel to advertise: an id (the recording's), topic and JSON schema.
struct LiveChannel {
  std::uint16_t id = 0;
  std::string topic;
  std::string schema_name;
  std::string schema;  ///< JSON Schema text
};

/// A message a client published (clientPublish): its channel's topic and schema name, and the
/// JSON text. Called on the server's thread.
using ClientMessageHandler = std::function<void(
    const std::string& topic, const std::string& schema_name, const std::string& json)>;

class FoxgloveServer {
 public:
  /// Most messages waiting for the server's thread; beyond, the oldest are dropped.
  static constexpr std::size_t kQueueLength = 256;
  /// Most bytes waiting to go to one client; a message for a client past it is dropped (a
  /// client that reads slowly or not at all costs at most this, plus one message, in memory,
  /// and never holds up publish() or the other clients).
  static constexpr std::size_t kClientBacklogBytes = 8u << 20;

  /// Listens on host:port (port 0: any free one) and serves `channels` until destroyed. With
  /// `on_client_message`, clients may publish (capability clientPublish, JSON encoding).
  [[nodiscard]] static Result<std::unique_ptr<FoxgloveServer>> start(
      const std::string& host, std::uint16_t port, std::vector<LiveChannel> channels,
      const std::string& name, std::uint64_t stamp_zero_unix_ns,
      ClientMessageHandler on_client_message = {});
  ~FoxgloveServer();  ///< closes every connection and stops the thread
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// One message of `channel` at `log_time_ns` (the drive's time): queued for the server's
  /// thread, never waiting for it or a client; the oldest is dropped when the queue is full.
  void publish(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& json);

  [[nodiscard]] std::uint16_t port() const;
  /// Messages dropped: from a full queue, and for a client too slow to take them.
  [[nodiscard]] std::uint64_t droppedQueued() const;
  [[nodiscard]] std::uint64_t droppedSlowClient() const;
  [[nodiscard]] std::uint64_t sent() const;
  /// The most bytes that ever waited to go to one client (at most kClientBacklogBytes and the
  /// largest message).
  [[nodiscard]] std::uint64_t peakClientBacklogBytes() const;

  struct Impl;

 private:
  explicit FoxgloveServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace colav::sim
