#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "colav/core/planner.hpp"
#include "colav/link/robot_link.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/simulated_robot.hpp"
#include "colav/sim/transport.hpp"

namespace colav::sim {

struct RobotNodeOptions {
  std::uint32_t robot_id = 1;
  std::optional<link::Key> key;
  double watchdog_s = 0.3;
  double control_timeout_s = 1.0;
};

/// A robot on the link: the scenario's simulator behind the robot side of the protocol and its
/// safety rules, stepped in real time on the robot's clock (colav-robot), or on a simulated
/// clock in tests. Everything a real base's software would do is here: hand received datagrams
/// to RobotLink, apply its control() to the motors at every step, publish scans.
class RobotNode {
 public:
  RobotNode(const Scenario& scenario, const RobotNodeOptions& options, Transport& transport);

  /// A received datagram, at robot time `now_s`.
  void receive(const Datagram& datagram, double now_s);
  /// The robot time of the next simulation step (the simulator's time now: a step decides the
  /// set-point for the step ahead).
  [[nodiscard]] double nextStepTime() const;
  /// One simulation step from now: the guard's set-point applied, odometry, heartbeats and a due
  /// scan sent, then the simulator advanced.
  void step();
  /// Serves in real time until `stop` is set: datagrams as they come, a step every 10 ms.
  void serve(const std::atomic<bool>& stop);

  [[nodiscard]] const SimulatedRobot& simulator() const { return robot_; }
  [[nodiscard]] const link::RobotLink& link() const { return link_; }
  /// Lines about changes of state (emergency stops, refused operators), with the robot time.
  void setLog(std::function<void(const std::string&)> log);

  /// How long a person's Twist (teleop()) drives the robot: without a newer one, the set-point
  /// is zero from the next step on and the robot brakes at full deceleration.
  static constexpr double kTeleopHoldS = 0.25;
  /// The robot's own look at its scans, for a live view and for teleop(): from now on every
  /// scan goes through a Planner of the scenario's parameters aimed at the scenario's goal (its
  /// grid and paths are what the live view shows; its command drives nothing), and each cycle
  /// is told to `on_cycle` (may be empty), as a drive's are to a recording.
  void watch(std::function<void(const CycleRecord&)> on_cycle);
  /// A person's Twist from outside the link (a live view's Teleop panel), from any thread. While
  /// no operator on the link is in control and no emergency stop is latched, it drives the
  /// robot: capped at every scan by Planner::limit (the planner's braking and footprint checks
  /// against that scan; watch() turns the planner on), then by the guard's limits and
  /// acceleration ramps, and stopped kTeleopHoldS after the last Twist. Ignored before watch().
  void teleop(const core::Command& wanted);
  /// Whether a person's Twist drives the robot now (the set-point of the last step was theirs).
  [[nodiscard]] bool teleoperated() const { return teleop_driving_; }

 private:
  [[nodiscard]] link::RobotReport report() const;
  /// With watch(): the scan `frame` of this step (null: none) through the planner, told to
  /// on_cycle; and the set-point to apply, the link's `link_set` or a person's Twist's.
  [[nodiscard]] link::Twist teleopStep(double t, const SensorFrame* frame,
                                       const link::Twist& link_set);
  /// The teleop guard's one operator (a person's Twists all come as one).
  static constexpr std::uint64_t kTeleopSession = 1;

  Transport& transport_;
  SimulatedRobot robot_;
  link::RobotLink link_;
  double origin_s_;  ///< the transport's clock at robot time 0
  SensorFrame frame_;  ///< the last scan (kept: no allocation per scan once warm)

  // watch() and teleop(): the planner, the last scan's cycle, the person's Twist.
  std::unique_ptr<core::Planner> planner_;
  std::function<void(const CycleRecord&)> on_cycle_;
  core::Target target_;
  core::Params params_;
  link::RobotGuard teleop_guard_;  ///< the guard's limits and ramps, for the person's Twist
  std::mutex teleop_mutex_;
  std::optional<core::Command> teleop_inbox_;  ///< the newest Twist, not yet taken by a step
  core::Command teleop_wanted_;                ///< the person's newest, as taken
  double teleop_at_s_ = -1e300;                ///< robot time it was taken
  core::Command teleop_limited_;               ///< after Planner::limit, at the last scan
  bool teleop_driving_ = false;
};

/// The robot-side limits of a scenario's robot.
[[nodiscard]] link::Limits limitsOf(const RobotSpec& robot);

}  // namespace colav::sim
