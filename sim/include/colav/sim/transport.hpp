#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "colav/core/result.hpp"

namespace colav::sim {

/// A datagram as a transport hands it over: its bytes and who sent it.
struct Datagram {
  std::vector<std::uint8_t> bytes;
  std::uint64_t peer = 0;  ///< an id for replies; 0 is the remote a transport connected to
};

/// Where datagrams go and come from, and the clock they are timed by: a UDP socket and the
/// steady clock, or, in tests, an in-process network on a simulated clock.
class Transport {
 public:
  virtual ~Transport() = default;
  /// Monotonic seconds.
  [[nodiscard]] virtual double now() const = 0;
  /// Sends a datagram to `peer` (0: the connected remote); a failure is dropped, as the network
  /// may drop it anyway.
  virtual void send(std::span<const std::uint8_t> bytes, std::uint64_t peer = 0) = 0;
  /// The next datagram, waiting until it comes or the clock reaches `until_s`.
  virtual std::optional<Datagram> receive(double until_s) = 0;
  /// A datagram from `peer` verified: keep its address for replies. Until then a sender holds
  /// only a place in a small ring that unverified senders overwrite, never a kept address.
  virtual void verified(std::uint64_t peer) { (void)peer; }
  /// "udp 127.0.0.1:5600", for status lines.
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// A UDP socket connected to `host:port` (the operator's side).
[[nodiscard]] Result<std::unique_ptr<Transport>> connectUdp(const std::string& host, int port);
/// UDP sockets bound to `port` (the robot's side; 0 takes a free port), with the port it got.
/// `address`: "loopback" (127.0.0.1 and ::1), "any" (every interface), or a host name or
/// numeric address of this machine.
struct BoundUdp {
  std::unique_ptr<Transport> transport;
  int port = 0;
  std::string address;  ///< what it is bound to, for the start-up line
};
[[nodiscard]] Result<BoundUdp> bindUdp(const std::string& address, int port);

/// Parses "udp://HOST:PORT" (HOST may be a name, an IPv4 address or [IPv6]).
struct UdpAddress {
  std::string host;
  int port = 0;
};
[[nodiscard]] Result<UdpAddress> parseUdpUrl(const std::string& url);

}  // namespace colav::sim
