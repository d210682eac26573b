#pragma once

// The robot's end of the link, without sockets: it takes the datagrams a robot receives, keeps
// the safety rules (RobotGuard), and makes the datagrams a robot sends (heartbeats, odometry,
// scans, notices). A robot's software gives it the bytes and the clock, and applies what
// control() returns to its motors: see sim/apps/colav_robot_main.cpp for a whole robot.

#include <array>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "colav/link/endpoint.hpp"
#include "colav/link/robot_guard.hpp"

namespace colav::link {

struct RobotLinkConfig {
  std::uint32_t robot_id = 1;
  std::optional<Key> key;
  GuardConfig guard;
  bool omni = false;
  bool simulated = false;  ///< a simulator: reports its collisions and true clearance
};

/// What the robot knows of itself now.
struct RobotReport {
  double x = 0.0, y = 0.0, theta = 0.0;
  Twist measured;
  bool collided = false;
  double clearance_m = std::numeric_limits<double>::infinity();  ///< a simulator's truth
};

/// A laser scan as the robot took it: `ranges_m` evenly spread from angle_min.
struct RobotScan {
  double stamp_s = 0.0;
  RobotReport pose;  ///< odometry when it was taken
  double angle_min = 0.0, angle_increment = 0.0, range_max = 0.0;
  double mount_x = 0.0, mount_y = 0.0, mount_theta = 0.0;
  std::span<const double> ranges_m;
};

class RobotLink {
 public:
  /// Sends `datagram` to `peer` (an id the transport gave with a received datagram).
  using Send = std::function<void(std::uint64_t peer, std::span<const std::uint8_t> datagram)>;

  static constexpr double kHeartbeatPeriodS = 1.0;
  static constexpr double kOdometryPeriodS = 0.05;
  static constexpr double kPeerTimeoutS = 3.0;  ///< operators heard within this get the data
  /// An echo of our stamp older than this in an operator's heartbeat opens nothing and counts
  /// for nothing: it was held up, or recorded.
  static constexpr double kEchoMaxAgeS = 1.0;
  static constexpr std::size_t kMaxOperators = 64;  ///< operator sessions kept (verified only)
  /// Anonymous refusals, for all senders together: unverified traffic earns no more replies.
  static constexpr double kRefusalsPerS = 4.0;
  /// Challenges to senders without the handshake: all together (a challenge is no larger than
  /// the heartbeat it answers, so this bounds bandwidth, not amplification), and per sender
  /// session, in a fixed table of hashed slots (no state grows with senders): a replayer of
  /// a few recorded sessions cannot use up the budget a new operator's hello needs.
  static constexpr double kChallengesPerS = 200.0;
  static constexpr double kChallengesPerSessionS = 0.25;  ///< seconds between two, per slot
  static constexpr std::size_t kChallengeSlots = 256;

  RobotLink(RobotLinkConfig config, Send send, std::uint64_t session = randomSession());

  /// A datagram from `peer`, at the robot's monotonic time `now_s`. True when it verified and
  /// its sender is an operator we keep: only then may the transport keep `peer`'s address.
  bool receive(std::span<const std::uint8_t> datagram, std::uint64_t peer, double now_s);
  /// Every control step: the set-point to apply for `dt_s` (the guard's), and heartbeats and
  /// odometry when they are due, from `report`.
  Twist control(const RobotReport& report, double now_s, double dt_s);
  /// Sends a scan (in segments) to the operators.
  void publishScan(const RobotScan& scan);

  [[nodiscard]] const RobotGuard& guard() const { return guard_; }
  [[nodiscard]] const LinkCounters& counters() const { return endpoint_.counters(); }
  [[nodiscard]] std::uint64_t session() const { return endpoint_.session(); }
  /// Messages that would change the robot's state (commands, releases, hand-overs) refused as
  /// late: the newest robot stamp they echo is older than the watchdog time (and one odometry
  /// period) on the robot's own clock, or ahead of it. A command that late describes a world
  /// that has moved on.
  [[nodiscard]] std::uint64_t lateCommands() const { return late_commands_; }
  /// Commands and releases refused because their session has not finished the handshake.
  [[nodiscard]] std::uint64_t unestablished() const { return unestablished_; }
  /// Anonymous refusals sent, and those the rate limit held back.
  [[nodiscard]] std::uint64_t refusalsSent() const { return refusals_sent_; }
  [[nodiscard]] std::uint64_t refusalsHeldBack() const { return refusals_held_back_; }
  /// Emergency stops latched since start (the current one's number while latched), and the
  /// operator session that latched it (0: an unsigned stop).
  [[nodiscard]] std::uint32_t latch() const { return latch_; }
  [[nodiscard]] std::uint64_t latchedBy() const { return latched_by_; }
  /// Operator sessions that finished the handshake and were heard within kPeerTimeoutS.
  [[nodiscard]] std::size_t establishedOperators(double now_s) const;
  /// Told every change of state, and every refused operator, as a line of text.
  std::function<void(const std::string&)> log;

 private:
  /// An operator session that finished the handshake (its heartbeat echoed our session and a
  /// fresh stamp of ours); nothing is kept for any other sender.
  /// A token bucket refilled at `per_s`, holding at most `per_s`.
  struct RateLimit {
    double per_s;
    double tokens = per_s;
    double clock_s = -1e300;
    bool take(double now_s);
  };
  struct Operator {
    std::uint64_t peer = 0;        ///< where its last timely datagram came from
    double last_heard_s = -1e300;  ///< its last timely datagram
    std::uint64_t beat_stamp_ns = 0;  ///< its newest heartbeat's stamp, echoed in ours
    double last_notice_s = -1e300;
  };
  [[nodiscard]] bool alive(const Operator& op, double now_s) const {
    return now_s - op.last_heard_s <= kPeerTimeoutS;
  }
  Operator* addOperator(std::uint64_t session, double now_s);
  void heartbeat(std::uint64_t session, const Operator& op, double now_s);
  void challenge(std::uint64_t peer, std::uint64_t session, std::uint64_t stamp_ns, double now_s);
  bool onHeartbeat(std::uint64_t peer, const Header& h, const Heartbeat& hb, double now_s);
  void onCommand(std::uint64_t session, Operator& op, const Header& h, const VelocityCommand& c,
                 bool late, double now_s);
  void onStop(std::uint64_t session, bool owned, double now_s);
  void onRelease(std::uint64_t session, Operator& op, const EmergencyRelease& r, bool late,
                 double now_s);
  void toPeers(const Payload& payload, double now_s);
  void sendOdometry(double now_s);
  void notice(std::uint64_t session, Operator& op, NoticeCode code, double now_s);
  void refuseAnonymously(std::uint64_t peer, double now_s);
  void sendRefusal(std::uint64_t peer, NoticeCode code, std::uint32_t robot_id, double now_s);
  void note(const std::string& line) const {
    if (log) log(line);
  }

  RobotLinkConfig config_;
  Send send_;
  Endpoint endpoint_;
  RobotGuard guard_;
  std::map<std::uint64_t, Operator> operators_;  ///< by operator session
  RobotReport report_;
  double last_heartbeat_s_ = -1e300;
  double last_odometry_s_ = -1e300;
  std::uint32_t scan_id_ = 0;
  std::uint32_t echo_sequence_ = 0;
  std::uint64_t echo_stamp_ns_ = 0;
  RobotState last_state_ = RobotState::kIdle;
  std::uint32_t latch_ = 0;
  std::uint64_t latched_by_ = 0;
  std::uint64_t late_commands_ = 0;
  std::uint64_t unestablished_ = 0;
  RateLimit refusals_{kRefusalsPerS};
  RateLimit challenges_{kChallengesPerS};
  std::uint64_t challenge_salt_ = randomSession();
  std::array<double, kChallengeSlots> challenged_s_ = [] {
    std::array<double, kChallengeSlots> a{};
    a.fill(-1e300);
    return a;
  }();
  std::uint64_t refusals_sent_ = 0;
  std::uint64_t refusals_held_back_ = 0;
};

}  // namespace colav::link
