// The live view's server (FoxgloveServer) with a client that subscribes and then never reads: a
// raw WebSocket client on a POSIX socket with a small receive buffer, so that nothing but the
// server's own per-client backlog can absorb what it is sent. The drive's side (publish) must
// go on as if nobody were there, the server must drop what the client cannot take and count it,
// and what waits for the client must stay bounded.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "colav/sim/foxglove_server.hpp"

namespace colav::sim {
namespace {

/// A client frame (masked, as RFC 6455 wants of clients; the mask is zero, so the payload
/// stays as it is).
std::string clientFrame(const std::string& text) {
  std::string f;
  f.push_back(static_cast<char>(0x81));  // FIN, text
  if (text.size() < 126) {
    f.push_back(static_cast<char>(0x80 | text.size()));
  } else {
    f.push_back(static_cast<char>(0x80 | 126));
    f.push_back(static_cast<char>((text.size() >> 8) & 0xff));
    f.push_back(static_cast<char>(text.size() & 0xff));
  }
  f.append(4, '\0');  // the mask
  return f + text;
}

/// Connects to 127.0.0.1:`port` with a receive buffer of `rcvbuf` bytes, does the WebSocket
/// handshake for foxglove.websocket.v1 and reads up to its end; -1 on failure.
int connectRaw(std::uint16_t port, int rcvbuf) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);  // before connect: the window
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  const std::string hello =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
      "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
  if (write(fd, hello.data(), hello.size()) != static_cast<ssize_t>(hello.size())) {
    close(fd);
    return -1;
  }
  std::string reply;
  char c = 0;
  while (reply.find("\r\n\r\n") == std::string::npos && read(fd, &c, 1) == 1) reply.push_back(c);
  if (reply.rfind("HTTP/1.1 101", 0) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

TEST(FoxgloveServer, AClientThatNeverReadsIsDroppedForAndHoldsUpNeitherTheDriveNorMemory) {
  std::vector<LiveChannel> channels{{1, "/scan", "foxglove.LaserScan", "{}"}};
  auto started = FoxgloveServer::start("127.0.0.1", 0, channels, "test", 0);
  ASSERT_TRUE(started.ok()) << started.error().message;
  std::unique_ptr<FoxgloveServer> server = std::move(started.value());
  const int fd = connectRaw(server->port(), 4096);
  ASSERT_GE(fd, 0) << "the handshake failed";
  const std::string subscribe =
      clientFrame(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})");
  ASSERT_EQ(write(fd, subscribe.data(), subscribe.size()), static_cast<ssize_t>(subscribe.size()));
  // Subscribed once a message goes out to it (the server's thread handles the subscribe).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::uint64_t published = 0;
  while (server->sent() == 0 && std::chrono::steady_clock::now() < until) {
    server->publish(1, 1, "{}");
    ++published;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(server->sent(), 0u) << "the subscription never took";
  // A drive that publishes 64 KiB a message, 1000 of them (64 MiB, eight times the backlog
  // a client may have), paced so that the server's queue never overflows: the client reads
  // nothing of it.
  const std::string message(64 << 10, 'x');
  constexpr int kMessages = 1000;
  for (int i = 0; i < kMessages; ++i) {
    server->publish(1, 2 + static_cast<std::uint64_t>(i), message);
    ++published;
    if (i % 16 == 15) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // Every publish returned (a blocking one would never have: the client reads nothing).
  // The server's thread has handled the queue once its counts add up.
  const auto settle = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  const auto handled = [&] {
    return server->sent() + server->droppedSlowClient() + server->droppedQueued();
  };
  while (handled() < published && std::chrono::steady_clock::now() < settle) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::uint64_t sent = server->sent(), dropped = server->droppedSlowClient();
  std::printf(
      "sent %llu, dropped (client too slow) %llu, dropped (queue) %llu, peak backlog %llu bytes\n",
      static_cast<unsigned long long>(sent), static_cast<unsigned long long>(dropped),
      static_cast<unsigned long long>(server->droppedQueued()),
      static_cast<unsigned long long>(server->peakClientBacklogBytes()));
  EXPECT_EQ(handled(), published);
  // Most of it dropped for the client, counted; what waited for it bounded by the backlog cap
  // and one message (with its 13 bytes of header and the frame's).
  EXPECT_GT(dropped, static_cast<std::uint64_t>(kMessages) / 2);
  EXPECT_LT(sent, static_cast<std::uint64_t>(kMessages) / 2);
  EXPECT_LE(server->peakClientBacklogBytes(),
            FoxgloveServer::kClientBacklogBytes + message.size() + 64);
  EXPECT_GT(server->peakClientBacklogBytes(),
            FoxgloveServer::kClientBacklogBytes / 2);  // it did back up
  server.reset();  // and it still ends (its destructor gives the closing handshakes a second)
  close(fd);
}

}  // namespace
}  // namespace colav::sim
