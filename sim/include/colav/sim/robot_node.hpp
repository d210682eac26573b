#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include "colav/link/robot_link.hpp"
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

 private:
  [[nodiscard]] link::RobotReport report() const;

  Transport& transport_;
  SimulatedRobot robot_;
  link::RobotLink link_;
  double origin_s_;  ///< the transport's clock at robot time 0
};

/// The robot-side limits of a scenario's robot.
[[nodiscard]] link::Limits limitsOf(const RobotSpec& robot);

}  // namespace colav::sim
