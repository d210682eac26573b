#pragma once

// One side of a link: its identity, its sequence numbers, and the filter every received
// datagram goes through before anything acts on it.

#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "colav/link/protocol.hpp"

namespace colav::link {

/// A random 64-bit session id, new for every process start (never 0).
[[nodiscard]] std::uint64_t randomSession();

/// What the filter refused, by reason (and what it let through).
struct LinkCounters {
  std::uint64_t accepted = 0;
  std::uint64_t too_short = 0;
  std::uint64_t malformed = 0;  ///< bad magic, version, type, length or field
  std::uint64_t bad_checksum = 0;
  std::uint64_t bad_tag = 0;
  std::uint64_t unsigned_refused = 0;  ///< keyed link, no tag (an unsigned e-stop is let through)
  std::uint64_t wrong_robot = 0;
  std::uint64_t stale = 0;  ///< a sequence not newer than the last of its session and type: old,
                            ///< duplicated or replayed
  /// Refusals the peer told us of in an anonymous notice (PROTOCOL.md, *Refusals*): what it did
  /// not take of ours, which our own counters cannot see.
  std::uint64_t refusals_heard = 0;
  [[nodiscard]] std::uint64_t refused() const {
    return too_short + malformed + bad_checksum + bad_tag + unsigned_refused + wrong_robot + stale;
  }
};

/// Why the filter refused the last datagram it refused, and what of its header could be read:
/// enough to answer it anonymously.
struct Refused {
  enum class Why { kUndecodable, kWrongRobot, kUnauthenticated, kStale } why = Why::kUndecodable;
  std::uint32_t robot_id = 0;  ///< as the datagram said (0 when undecodable)
  MessageType type = MessageType::kHeartbeat;
};

/// A datagram the filter let through.
struct Accepted {
  Message message;
  bool authenticated = false;
};

class Endpoint {
 public:
  /// `key`: authenticate what we send, and refuse what is not authenticated (but an emergency
  /// stop). Without a key anyone on the network can drive: warn the person.
  Endpoint(std::uint32_t robot_id, std::optional<Key> key, std::uint64_t session = randomSession());

  [[nodiscard]] std::uint32_t robotId() const { return robot_id_; }
  [[nodiscard]] std::uint64_t session() const { return session_; }
  [[nodiscard]] bool keyed() const { return key_.has_value(); }

  /// Encodes `payload` with this side's header and the next sequence number of its type.
  [[nodiscard]] std::vector<std::uint8_t> make(const Payload& payload, std::uint64_t stamp_ns);

  /// Decodes and filters a datagram: empty (and counted) when it is malformed, too short, for
  /// another robot, stale or replayed, or (keyed) its tag does not verify or it has none.
  [[nodiscard]] std::optional<Accepted> accept(std::span<const std::uint8_t> datagram);

  [[nodiscard]] const LinkCounters& counters() const { return counters_; }
  /// The last refusal (valid after accept() returned empty).
  [[nodiscard]] const Refused& lastRefused() const { return refused_; }
  /// An anonymous refusal to answer a datagram we did not take: session, sequence and stamp 0,
  /// the refused datagram's own robot id, unsigned; it tells nothing about us but that we
  /// refused (PROTOCOL.md, *Refusals*).
  [[nodiscard]] static std::vector<std::uint8_t> refusal(NoticeCode code, std::uint32_t robot_id);

  /// Sender sessions remembered (for replay protection across a peer's restarts).
  static constexpr std::size_t kRememberedSessions = 1024;

 private:
  std::uint32_t robot_id_;
  std::optional<Key> key_;
  std::uint64_t session_;
  std::array<std::uint32_t, kMessageTypes> next_sequence_{};
  /// The last sequence seen per peer session and type; the session verified longest ago is
  /// forgotten first.
  struct Seen {
    std::array<std::uint32_t, kMessageTypes> last{};
    std::uint64_t used = 0;
  };
  std::map<std::uint64_t, Seen> seen_;
  std::uint64_t use_clock_ = 0;
  LinkCounters counters_;
  Refused refused_;
  std::optional<Accepted> refuse(Refused::Why why, const Header& h);
};

/// The offset of a peer's clock from ours without synchronised clocks: the smallest
/// (our time - its stamp) seen, each sample allowed to age upward by at most kMaxDrift seconds a
/// second, so that a peer's clock running slower than ours is followed but a delay that grows
/// (a relay ramping it up) is not taken for one. A stamp's age is then our time - offset -
/// stamp: latency beyond the smallest seen.
class ClockOffset {
 public:
  /// 1,000 ppm: twice the most NTP slews a clock by.
  static constexpr double kMaxDrift = 1e-3;
  void add(double now_s, double stamp_s);
  [[nodiscard]] bool known() const { return known_; }
  /// The offset at our time `now_s`.
  [[nodiscard]] double value(double now_s) const {
    return offset_ + kMaxDrift * std::max(0.0, now_s - at_s_);
  }
  /// How old a stamp of the peer's is, at our time `now_s` (0 before any sample).
  [[nodiscard]] double age(double now_s, double stamp_s) const {
    return known_ ? now_s - value(now_s) - stamp_s : 0.0;
  }

 private:
  bool known_ = false;
  double offset_ = 0.0;  ///< the bound at `at_s_`
  double at_s_ = 0.0;
};

/// A whole laser scan, put together from its segments.
struct AssembledScan {
  std::uint32_t scan_id = 0;
  std::uint64_t stamp_ns = 0;
  ScanSegment first;  ///< the pose, velocity and geometry (of segment 0)
  std::vector<std::uint16_t> ranges_mm;
};

/// Puts scans together from segments in any order; a scan with a segment missing is dropped
/// when a newer scan completes (counted), never delivered in part.
class ScanAssembler {
 public:
  /// Takes a segment; a scan it completes comes back.
  [[nodiscard]] std::optional<AssembledScan> add(const ScanSegment& segment);
  [[nodiscard]] std::uint64_t incomplete() const { return incomplete_; }

 private:
  struct Partial {
    AssembledScan scan;
    std::vector<bool> have;
    std::size_t missing = 0;
  };
  std::map<std::uint32_t, Partial> partial_;
  std::optional<std::uint32_t> last_complete_;
  std::uint64_t incomplete_ = 0;
};

}  // namespace colav::link
