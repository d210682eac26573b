#pragma once

// The operator's end of the link, without sockets: it makes the datagrams an operator sends
// (heartbeats, velocity commands, emergency stops) and keeps what the robot reports (its limits,
// state, odometry, whole scans), with the link's health: round-trip time, loss, quiet time.

#include <array>
#include <deque>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "colav/link/endpoint.hpp"
#include "colav/link/robot_guard.hpp"

namespace colav::link {

/// What an operator knows of the robot and the link, at a moment.
struct LinkStatus {
  bool connected = false;     ///< a robot heartbeat was heard in this robot session
  bool keyed = false;         ///< our datagrams are authenticated
  double rtt_s = -1.0;        ///< smoothed round-trip time (< 0: none measured yet)
  double rtt_max_s = -1.0;    ///< the largest of the last few
  double loss = 0.0;          ///< fraction of the robot's datagrams lost, over the last seconds
  double quiet_s = -1.0;      ///< since the last valid datagram (< 0: none yet)
  double scan_age_s = -1.0;   ///< age of the newest scan (< 0: none yet)
  RobotState state = RobotState::kIdle;
  bool emergency_latched = false;
  bool collided = false;      ///< a simulated robot reports a collision
  bool in_control = false;    ///< the robot names us as its operator
  std::uint32_t latch = 0;    ///< the robot's emergency stops so far (the current one's number)
  bool latched_by_us = false; ///< the latched stop is ours (ours to release)
  bool latched_by_other = false;  ///< another operator's signed stop: its to release
  std::string notice;         ///< the robot's last refusal, if recent
  /// The robot's refusals of what we sent, as it told us: signed notices, and anonymous ones
  /// for datagrams it could not take as ours (a key mismatch, or a replayer or a second sender
  /// using our session: then our commands are refused as stale).
  std::uint64_t refused_by_robot = 0;
  LinkCounters counters;
};

class OperatorLink {
 public:
  OperatorLink(std::uint32_t robot_id, std::optional<Key> key,
               std::uint64_t session = randomSession());

  /// A heartbeat's echo of our stamp older than this opens no robot session.
  static constexpr double kEchoMaxAgeS = 1.0;
  /// Robot sessions we have left, remembered so that none is ever taken up again.
  static constexpr std::size_t kRetiredSessions = 64;

  /// A datagram from the robot, at our monotonic time `now_s`.
  void receive(std::span<const std::uint8_t> datagram, double now_s);
  /// The robot asked for our heartbeat (a challenge, or a new session to confirm): send one now.
  [[nodiscard]] bool heartbeatDue() const { return heartbeat_due_; }

  [[nodiscard]] std::vector<std::uint8_t> heartbeat(double now_s);
  /// A velocity command for the robot's current session (empty before the handshake).
  [[nodiscard]] std::vector<std::uint8_t> command(const Twist& t, bool deadman, double now_s);
  /// Hands control back (a zero command with the release flag).
  [[nodiscard]] std::vector<std::uint8_t> releaseControl(double now_s);
  [[nodiscard]] std::vector<std::uint8_t> emergencyStop(double now_s);
  [[nodiscard]] std::vector<std::uint8_t> releaseEmergency(double now_s);

  /// The newest whole scan not taken yet.
  [[nodiscard]] std::optional<AssembledScan> takeScan();
  /// The robot's clock at our time `now_s`, estimated from its stamps (the smallest offset seen,
  /// so one-way latency makes it lag, never lead).
  [[nodiscard]] double robotTime(double now_s) const;

  [[nodiscard]] LinkStatus status(double now_s) const;
  /// The handshake is done: the robot answered our session with its whole heartbeat.
  [[nodiscard]] bool connected() const { return robot_session_ != 0 && established_; }
  [[nodiscard]] const Heartbeat& robotHeartbeat() const { return robot_heartbeat_; }
  [[nodiscard]] const std::optional<Odometry>& odometry() const { return odometry_; }
  [[nodiscard]] double minClearance() const { return min_clearance_m_; }
  [[nodiscard]] bool keyed() const { return endpoint_.keyed(); }
  /// Our own session (new with every process).
  [[nodiscard]] std::uint64_t session() const { return endpoint_.session(); }
  /// The robot's session (0: none yet), and how many times it changed (a robot restarted).
  [[nodiscard]] std::uint64_t robotSession() const { return robot_session_; }
  [[nodiscard]] int robotRestarts() const { return robot_restarts_; }

 private:
  void countSequence(const Header& h);
  /// A robot heartbeat from another session than ours: taken up when it echoes our session and
  /// a fresh stamp of ours, and was never left before. True when it was.
  bool adopt(const Header& h, const Heartbeat& hb, double now_s);

  Endpoint endpoint_;
  std::uint64_t robot_session_ = 0;
  bool established_ = false;
  bool heartbeat_due_ = false;
  std::uint64_t robot_stamp_ns_ = 0;  ///< the newest stamp of the robot session's, echoed
  std::deque<std::uint64_t> retired_;
  std::uint64_t notices_ = 0;
  int robot_restarts_ = 0;
  Heartbeat robot_heartbeat_;
  std::optional<Odometry> odometry_;
  ScanAssembler assembler_;
  std::optional<AssembledScan> scan_;
  double scan_stamp_s_ = -1.0;  ///< the newest whole scan's, robot clock
  double last_heard_s_ = -1.0;
  ClockOffset clock_;
  double rtt_s_ = -1.0;
  std::uint32_t last_echo_ = 0;
  std::deque<double> rtts_;
  std::string notice_;
  double notice_s_ = -1e300;
  double min_clearance_m_ = std::numeric_limits<double>::infinity();
  // Loss: the robot's sequence gaps per type, in windows of a few seconds.
  std::array<std::uint32_t, kMessageTypes> last_seq_{};
  double window_start_s_ = 0.0;
  double got_ = 0, lost_ = 0, last_loss_ = 0.0;
};

}  // namespace colav::link
