#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>

#include "colav/sim/transport.hpp"

namespace colav::sim {
namespace {

std::string errnoText() { return std::strerror(errno); }

std::string addressText(const sockaddr_storage& a) {
  char host[NI_MAXHOST] = "?", port[NI_MAXSERV] = "?";
  getnameinfo(reinterpret_cast<const sockaddr*>(&a), sizeof a, host, sizeof host, port, sizeof port,
              NI_NUMERICHOST | NI_NUMERICSERV);
  return std::string(host) + ":" + port;
}

class UdpTransport final : public Transport {
 public:
  UdpTransport(int fd, std::optional<sockaddr_storage> remote, socklen_t remote_len)
      : fd_(fd), remote_(remote), remote_len_(remote_len) {}
  ~UdpTransport() override { ::close(fd_); }
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  [[nodiscard]] double now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  void send(std::span<const std::uint8_t> bytes, std::uint64_t peer) override {
    if (peer == 0) {
      if (remote_) {
        ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&*remote_),
                 remote_len_);
      }
      return;
    }
    const auto it = peers_.find(peer);
    if (it == peers_.end()) return;
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&it->second.addr),
             it->second.len);
  }

  std::optional<Datagram> receive(double until_s) override {
    for (;;) {
      const double wait_s = until_s - now();
      pollfd p{fd_, POLLIN, 0};
      const int ms = wait_s > 0 ? static_cast<int>(std::ceil(wait_s * 1000.0)) : 0;
      const int r = ::poll(&p, 1, ms);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return std::nullopt;
      Datagram d;
      d.bytes.resize(2048);  // larger than any valid datagram: an oversized one is seen as such
      sockaddr_storage from{};
      socklen_t len = sizeof from;
      // Never blocks: poll can call a socket readable whose datagram the kernel then drops (a
      // bad checksum), and a blocked read would hold up the control step and its watchdog.
      const ssize_t n = ::recvfrom(fd_, d.bytes.data(), d.bytes.size(), MSG_DONTWAIT,
                                   reinterpret_cast<sockaddr*>(&from), &len);
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN || errno == ECONNREFUSED) {
          if (now() >= until_s) return std::nullopt;
          continue;  // ECONNREFUSED: an ICMP for an earlier send, nothing to read
        }
        return std::nullopt;
      }
      d.bytes.resize(static_cast<size_t>(n));
      d.peer = remote_ ? 0 : peerId(from, len);
      return d;
    }
  }

  [[nodiscard]] std::string describe() const override {
    return remote_ ? "udp " + addressText(*remote_) : "udp";
  }

 private:
  struct Peer {
    sockaddr_storage addr;
    socklen_t len;
  };
  std::uint64_t peerId(const sockaddr_storage& from, socklen_t len) {
    const std::string key = addressText(from);
    auto [it, fresh] = ids_.try_emplace(key, ids_.size() + 1);
    if (fresh) {
      if (peers_.size() >= kMaxPeers) {  // a flood of senders: forget the oldest
        ids_.erase(addressText(peers_.begin()->second.addr));
        peers_.erase(peers_.begin());
      }
      it->second = next_id_++;
      peers_[it->second] = {from, len};
    }
    return it->second;
  }

  static constexpr size_t kMaxPeers = 256;
  int fd_;
  std::optional<sockaddr_storage> remote_;
  socklen_t remote_len_;
  std::map<std::string, std::uint64_t> ids_;
  std::map<std::uint64_t, Peer> peers_;
  std::uint64_t next_id_ = 1;
};

}  // namespace

Result<std::unique_ptr<Transport>> connectUdp(const std::string& host, int port) {
  if (port <= 0 || port > 65535) return Error{"udp port " + std::to_string(port) + " out of range"};
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (const int e = getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found); e != 0) {
    return Error{"udp://" + host + ":" + std::to_string(port) + ": " + gai_strerror(e)};
  }
  const int fd = ::socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
  if (fd < 0) {
    freeaddrinfo(found);
    return Error{"cannot open a UDP socket: " + errnoText()};
  }
  sockaddr_storage remote{};
  std::memcpy(&remote, found->ai_addr, found->ai_addrlen);
  const auto len = static_cast<socklen_t>(found->ai_addrlen);
  freeaddrinfo(found);
  return std::unique_ptr<Transport>(std::make_unique<UdpTransport>(fd, remote, len));
}

Result<BoundUdp> bindUdp(int port) {
  if (port < 0 || port > 65535) return Error{"udp port " + std::to_string(port) + " out of range"};
  const int fd = ::socket(AF_INET6, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{"cannot open a UDP socket: " + errnoText()};
  const int no = 0;
  ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &no, sizeof no);  // IPv4 too
  sockaddr_in6 addr{};
  addr.sin6_family = AF_INET6;
  addr.sin6_addr = in6addr_any;
  addr.sin6_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = errnoText();
    ::close(fd);
    return Error{"cannot bind UDP port " + std::to_string(port) + ": " + why};
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  BoundUdp b;
  b.port = ntohs(addr.sin6_port);
  b.transport = std::make_unique<UdpTransport>(fd, std::nullopt, 0);
  return b;
}

Result<UdpAddress> parseUdpUrl(const std::string& url) {
  const std::string scheme = "udp://";
  const auto bad = [&url](const std::string& why) {
    return Error{"robot address '" + url + "': " + why + " (expected udp://HOST:PORT)"};
  };
  if (!url.starts_with(scheme)) return bad("not a udp:// address");
  std::string rest = url.substr(scheme.size());
  UdpAddress a;
  std::string port;
  if (!rest.empty() && rest.front() == '[') {
    const auto close = rest.find(']');
    if (close == std::string::npos || close + 1 >= rest.size() || rest[close + 1] != ':') {
      return bad("an IPv6 address needs [ADDRESS]:PORT");
    }
    a.host = rest.substr(1, close - 1);
    port = rest.substr(close + 2);
  } else {
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) return bad("no port");
    a.host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
  }
  if (a.host.empty()) return bad("no host");
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p <= 0 || p > 65535) return bad("port must be 1-65535");
  a.port = static_cast<int>(p);
  return a;
}

}  // namespace colav::sim
