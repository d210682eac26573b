#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "colav/core/types.hpp"

namespace colav::sim {

class World;

/// The ground truth after one simulation step, as only a simulator knows it.
struct SimState {
  double t_s = 0.0;
  core::Pose2 pose;          ///< true pose
  core::Velocity velocity;   ///< true velocity, robot frame
  core::Command command;     ///< the set-point being followed (after the base's limits)
  double clearance_m = 0.0;  ///< footprint to the nearest obstacle (+inf: none near)
  bool collided = false;     ///< the footprint touches or overlaps an obstacle
};

/// What a robot reports once per scan: the scan, the odometry pose and the measured velocity
/// (robot frame), stamped with the robot's time when the scan was taken.
struct SensorFrame {
  double stamp_s = 0.0;
  core::LaserScan scan;
  core::Pose2 pose;
  core::Velocity velocity;
};

/// A robot the planner drives: the simulator, a UDP robot, a log replay. The runner and the
/// studio talk only to this interface. What only a simulation knows (the true state, the world's
/// shapes) is optional: a backend without it is judged from its odometry, once a frame.
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  /// A short name for status lines ("simulator", "udp 10.0.0.2:5600").
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Waits for the next scan (a simulator advances its clock to it) and fills `frame`; false
  /// when no more will come (the drive ended, the link closed, the log is over).
  virtual bool nextFrame(SensorFrame& frame) = 0;
  /// The velocity set-point from now until the next one.
  virtual void sendCommand(const core::Command& command) = 0;
  /// Stops the robot: a zero command now, whatever comes after.
  virtual void stop() = 0;
  /// Stops the robot and keeps it stopped, whatever comes, until releaseEmergency(): a robot
  /// that latches one itself (over a link) is told to; others are stopped here.
  virtual void emergencyStop() { stop(); }
  virtual void releaseEmergency() {}
  /// The set-point in force now (after the base's limits where the backend knows them).
  [[nodiscard]] virtual core::Command command() const = 0;

  /// The true state now, where the backend has one (a simulator, or a robot that runs one and
  /// reports it); empty for a real robot.
  [[nodiscard]] virtual std::optional<SimState> truth() const { return std::nullopt; }
  /// Whether the robot has touched an obstacle, where the backend can know (a simulator, here
  /// or at the far end of a link); empty for a real robot.
  [[nodiscard]] virtual std::optional<bool> sawCollision() const { return std::nullopt; }
  /// The smallest true clearance so far, where known.
  [[nodiscard]] virtual std::optional<double> minClearance() const { return std::nullopt; }
  /// Has `observer` called after every simulation step (its false ends the drive: nextFrame
  /// then returns false); false when the backend has no steps to observe.
  virtual bool observeSteps(std::function<bool(const SimState&)> observer) {
    (void)observer;
    return false;
  }
  /// The world's obstacles, where the backend knows them (for views and the judgement of a goal
  /// inside an obstacle); null otherwise.
  [[nodiscard]] virtual const World* world() const { return nullptr; }
  /// Whether nextFrame() waits for the wall clock (a real or remote robot) rather than
  /// computing the next frame at once (a simulator, a log replayed as fast as possible).
  [[nodiscard]] virtual bool realTime() const { return false; }
  /// Time beyond one planner cycle before a command acts: a link's round trip and a remote
  /// robot's watchdog. The planner's reaction time is raised to it.
  [[nodiscard]] virtual double reactionAllowance() const { return 0.0; }
  /// A recorded drive played back: its end is the drive's end, not a failure.
  [[nodiscard]] virtual bool isReplay() const { return false; }
  /// Why nextFrame() returned false, when it was a failure.
  [[nodiscard]] virtual std::string error() const { return {}; }
};

}  // namespace colav::sim
