#pragma once

// The robot's end of the link, without sockets: it takes the datagrams a robot receives, keeps
// the safety rules (RobotGuard), and makes the datagrams a robot sends (heartbeats, odometry,
// scans, notices). A robot's software gives it the bytes and the clock, and applies what
// control() returns to its motors: see sim/apps/colav_robot_main.cpp for a whole robot.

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

  RobotLink(RobotLinkConfig config, Send send, std::uint64_t session = randomSession());

  /// A datagram from `peer`, at the robot's monotonic time `now_s`.
  void receive(std::span<const std::uint8_t> datagram, std::uint64_t peer, double now_s);
  /// Every control step: the set-point to apply for `dt_s` (the guard's), and heartbeats and
  /// odometry when they are due, from `report`.
  Twist control(const RobotReport& report, double now_s, double dt_s);
  /// Sends a scan (in segments) to the operators.
  void publishScan(const RobotScan& scan);

  [[nodiscard]] const RobotGuard& guard() const { return guard_; }
  [[nodiscard]] const LinkCounters& counters() const { return endpoint_.counters(); }
  [[nodiscard]] std::uint64_t session() const { return endpoint_.session(); }
  /// Commands refused as older than the watchdog time when they came (a stalled network's
  /// backlog): a command that late describes a world that has moved on.
  [[nodiscard]] std::uint64_t lateCommands() const { return late_commands_; }
  /// Told every change of state, and every refused operator, as a line of text.
  std::function<void(const std::string&)> log;

 private:
  struct Peer {
    double last_heard_s = -1e300;
    std::uint64_t session = 0;
    double last_notice_s = -1e300;
    bool trusted = false;  ///< authenticated (or the link has no key): it may have our data
    ClockOffset clock;     ///< its clock's offset, for the age of its commands
  };
  void toPeers(const Payload& payload, double now_s);
  void sendOdometry(double now_s);
  void notice(std::uint64_t peer, NoticeCode code, double now_s);
  void forgetQuietPeers(double now_s);
  static constexpr std::size_t kMaxPeers = 256;
  void note(const std::string& line) const {
    if (log) log(line);
  }

  RobotLinkConfig config_;
  Send send_;
  Endpoint endpoint_;
  RobotGuard guard_;
  std::map<std::uint64_t, Peer> peers_;
  RobotReport report_;
  double last_heartbeat_s_ = -1e300;
  double last_odometry_s_ = -1e300;
  std::uint32_t scan_id_ = 0;
  std::uint32_t echo_sequence_ = 0;
  std::uint64_t echo_stamp_ns_ = 0;
  RobotState last_state_ = RobotState::kIdle;
  std::uint64_t late_commands_ = 0;
};

}  // namespace colav::link
