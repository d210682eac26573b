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
#include <algorithm>
#include <array>
#include <map>
#include <vector>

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
  /// `fds`: the sockets it owns (a robot may listen on 127.0.0.1 and ::1 at once); `remote`: the
  /// address of a connected operator's robot.
  UdpTransport(std::vector<int> fds, std::optional<sockaddr_storage> remote, socklen_t remote_len)
      : fds_(std::move(fds)), remote_(remote), remote_len_(remote_len) {}
  ~UdpTransport() override {
    for (const int fd : fds_) ::close(fd);
  }
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  [[nodiscard]] double now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  void send(std::span<const std::uint8_t> bytes, std::uint64_t peer) override {
    if (peer == 0) {
      if (remote_) ::send(fds_.front(), bytes.data(), bytes.size(), 0);  // connected: to it only
      return;
    }
    const Address* to = find(peer);
    if (to == nullptr) return;
    ::sendto(fds_[to->socket], bytes.data(), bytes.size(), 0,
             reinterpret_cast<const sockaddr*>(&to->addr), to->len);
  }

  std::optional<Datagram> receive(double until_s) override {
    std::vector<pollfd> polled(fds_.size());
    for (;;) {
      const double wait_s = until_s - now();
      for (std::size_t i = 0; i < fds_.size(); ++i) polled[i] = {fds_[i], POLLIN, 0};
      const int ms = wait_s > 0 ? static_cast<int>(std::ceil(wait_s * 1000.0)) : 0;
      const int r = ::poll(polled.data(), polled.size(), ms);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return std::nullopt;
      // Take turns among the sockets, so that a flood on one does not starve the other.
      for (std::size_t k = 0; k < fds_.size(); ++k) {
        const std::size_t i = (next_socket_ + k) % fds_.size();
        if ((polled[i].revents & POLLIN) == 0) continue;
        next_socket_ = i + 1;
        Datagram d;
        d.bytes.resize(2048);  // larger than any valid datagram: an oversized one is seen as such
        sockaddr_storage from{};
        socklen_t len = sizeof from;
        // Never blocks: poll can call a socket readable whose datagram the kernel then drops (a
        // bad checksum), and a blocked read would hold up the control step and its watchdog.
        const ssize_t n = ::recvfrom(fds_[i], d.bytes.data(), d.bytes.size(), MSG_DONTWAIT,
                                     reinterpret_cast<sockaddr*>(&from), &len);
        if (n < 0) continue;  // EAGAIN, EINTR, or ECONNREFUSED (an ICMP for an earlier send)
        d.bytes.resize(static_cast<size_t>(n));
        d.peer = remote_ ? 0 : peerId(from, len, i);
        return d;
      }
      if (now() >= until_s) return std::nullopt;
    }
  }

  void verified(std::uint64_t peer) override {
    // Kept addresses are given only to verified senders; one heard validly within the last few
    // seconds is never given up, so a flood of junk from many ports costs the operator nothing.
    const double t = now();
    if (const auto it = kept_.find(peer); it != kept_.end()) {
      it->second.verified_s = t;
      return;
    }
    const auto slot = std::find_if(ring_.begin(), ring_.end(),
                                   [peer](const Address& a) { return a.id == peer; });
    if (slot == ring_.end()) return;  // overwritten since: it will be heard again
    if (kept_.size() >= kMaxKept) {
      auto oldest = kept_.begin();
      for (auto it = kept_.begin(); it != kept_.end(); ++it) {
        if (it->second.verified_s < oldest->second.verified_s) oldest = it;
      }
      if (t - oldest->second.verified_s < kKeptS) return;  // all in use: this one waits
      kept_.erase(oldest);
    }
    Address kept = *slot;
    kept.verified_s = t;
    kept_[peer] = kept;
    slot->id = 0;
  }

  [[nodiscard]] std::string describe() const override {
    return remote_ ? "udp " + addressText(*remote_) : "udp";
  }

  /// Addresses held (kept and in the ring): bounded whatever comes.
  static constexpr std::size_t kMaxKept = 256;
  static constexpr std::size_t kRingSize = 16;
  static constexpr double kKeptS = 5.0;

 private:
  struct Address {
    std::uint64_t id = 0;
    sockaddr_storage addr{};
    socklen_t len = 0;
    std::size_t socket = 0;
    double verified_s = -1e300;
  };
  [[nodiscard]] static bool same(const Address& a, const sockaddr_storage& from, socklen_t len,
                                 std::size_t socket) {
    return a.id != 0 && a.len == len && a.socket == socket && std::memcmp(&a.addr, &from, len) == 0;
  }
  [[nodiscard]] const Address* find(std::uint64_t id) const {
    if (const auto it = kept_.find(id); it != kept_.end()) return &it->second;
    for (const Address& a : ring_) {
      if (a.id == id) return &a;
    }
    return nullptr;
  }
  std::uint64_t peerId(const sockaddr_storage& from, socklen_t len, std::size_t socket) {
    for (const auto& [id, a] : kept_) {
      if (same(a, from, len, socket)) return id;
    }
    for (const Address& a : ring_) {
      if (same(a, from, len, socket)) return a.id;
    }
    // A sender not verified yet: a place in the ring, overwritten in turn by the next ones.
    Address& slot = ring_[ring_next_++ % kRingSize];
    slot.id = next_id_++;
    std::memcpy(&slot.addr, &from, len);
    slot.len = len;
    slot.socket = socket;
    return slot.id;
  }

  std::vector<int> fds_;
  std::size_t next_socket_ = 0;
  std::optional<sockaddr_storage> remote_;
  socklen_t remote_len_;
  std::map<std::uint64_t, Address> kept_;
  std::array<Address, kRingSize> ring_{};
  std::size_t ring_next_ = 0;
  std::uint64_t next_id_ = 1;
};

/// One UDP socket bound to `addr` (IPv6 sockets take IPv4 too when `dual`).
Result<int> bindSocket(const sockaddr* addr, socklen_t len, bool dual, const std::string& what) {
  const int fd = ::socket(addr->sa_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{"cannot open a UDP socket: " + errnoText()};
  if (addr->sa_family == AF_INET6) {
    const int v6only = dual ? 0 : 1;
    ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &v6only, sizeof v6only);
  }
  if (::bind(fd, addr, len) != 0) {
    const std::string why = errnoText();
    ::close(fd);
    return Error{"cannot bind UDP " + what + ": " + why};
  }
  return fd;
}

int boundPort(int fd) {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  return a.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&a)->sin6_port)
                                 : ntohs(reinterpret_cast<sockaddr_in*>(&a)->sin_port);
}

}  // namespace

Result<std::unique_ptr<Transport>> connectUdp(const std::string& host, int port) {
  if (port <= 0 || port > 65535) return Error{"udp port " + std::to_string(port) + " out of range"};
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (const int e = getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
      e != 0) {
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
  // Connected: the kernel then delivers only the robot's datagrams to us, so a stranger cannot
  // put another robot (sharing the key and id) in its place.
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&remote), len) != 0) {
    const std::string why = errnoText();
    ::close(fd);
    return Error{"udp://" + host + ":" + std::to_string(port) + ": " + why};
  }
  return std::unique_ptr<Transport>(
      std::make_unique<UdpTransport>(std::vector<int>{fd}, remote, len));
}

Result<BoundUdp> bindUdp(const std::string& address, int port) {
  if (port < 0 || port > 65535) return Error{"udp port " + std::to_string(port) + " out of range"};
  const std::string what = address + " port " + std::to_string(port);
  std::vector<int> fds;
  if (address == "loopback") {
    // 127.0.0.1 first (its port, when 0 was asked, is the one ::1 takes too), then ::1 where the
    // machine has IPv6: "localhost" resolves to either.
    sockaddr_in v4{};
    v4.sin_family = AF_INET;
    v4.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    v4.sin_port = htons(static_cast<std::uint16_t>(port));
    auto fd4 = bindSocket(reinterpret_cast<sockaddr*>(&v4), sizeof v4, false, what);
    if (!fd4) return fd4.error();
    fds.push_back(fd4.value());
    sockaddr_in6 v6{};
    v6.sin6_family = AF_INET6;
    v6.sin6_addr = in6addr_loopback;
    v6.sin6_port = htons(static_cast<std::uint16_t>(boundPort(fds.front())));
    if (auto fd6 = bindSocket(reinterpret_cast<sockaddr*>(&v6), sizeof v6, false, what)) {
      fds.push_back(fd6.value());
    }
  } else if (address == "any") {
    sockaddr_in6 any{};
    any.sin6_family = AF_INET6;
    any.sin6_addr = in6addr_any;
    any.sin6_port = htons(static_cast<std::uint16_t>(port));
    auto fd = bindSocket(reinterpret_cast<sockaddr*>(&any), sizeof any, true, what);
    if (!fd) return fd.error();
    fds.push_back(fd.value());
  } else {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* found = nullptr;
    if (const int e = getaddrinfo(address.c_str(), std::to_string(port).c_str(), &hints, &found);
        e != 0) {
      return Error{"cannot bind UDP " + what + ": " + gai_strerror(e)};
    }
    auto fd = bindSocket(found->ai_addr, static_cast<socklen_t>(found->ai_addrlen), false, what);
    freeaddrinfo(found);
    if (!fd) return fd.error();
    fds.push_back(fd.value());
  }
  BoundUdp b;
  b.port = boundPort(fds.front());
  b.address = address;
  b.transport = std::make_unique<UdpTransport>(std::move(fds), std::nullopt, 0);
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
  if (const auto extra = port.find_first_of("/?#"); extra != std::string::npos) {
    std::string why = "'";
    why.append(port, extra, std::string::npos).append("' after the port: nothing may follow it");
    return bad(why);
  }
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p <= 0 || p > 65535) return bad("port must be 1-65535");
  a.port = static_cast<int>(p);
  return a;
}

}  // namespace colav::sim
