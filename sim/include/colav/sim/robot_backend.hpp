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

/// Faster than this (its fastest point, m/s) a robot that touches an obstacle drove into it.
inline constexpr double kAtFaultSpeedMps = 0.05;

/// The first touch of an obstacle, as the ground truth saw it. The robot is at fault when it
/// moved faster than kAtFaultSpeedMps, or when something it touches stands still; otherwise it
/// stood and was hit by something moving (a person walking into a robot that had stopped).
struct Contact {
  double t_s = 0.0;
  /// The footprint's fastest point: |v| plus |omega| times its reach.
  double robot_speed_mps = 0.0;
  int obstacle = -1;             ///< the one touched: a still one when any is, else the first
  bool obstacle_moving = false;  ///< every obstacle touched was moving (or had just appeared)
  bool at_fault = true;
};

/// What only a simulation knows about a drive: collisions and the true clearance, and where the
/// simulator runs here, the true state step by step and the world's shapes. A simulator at the
/// far end of a link tells only the first two. A real robot has none.
class GroundTruth {
 public:
  virtual ~GroundTruth() = default;

  /// Whether the robot has touched an obstacle so far.
  [[nodiscard]] virtual bool sawCollision() const = 0;
  /// The smallest true clearance so far (+inf: no obstacle was ever near).
  [[nodiscard]] virtual double minClearance() const = 0;
  /// The true state now; empty when only collisions and clearance are told (over a link).
  [[nodiscard]] virtual std::optional<SimState> truth() const { return std::nullopt; }
  /// The first contact with an obstacle, once there was one, where the truth tells who ran
  /// into whom.
  [[nodiscard]] virtual std::optional<Contact> contact() const { return std::nullopt; }
  /// Has `observer` called after every simulation step from now on (its false ends the drive:
  /// the backend's nextFrame() then returns false until an observer is set again); false when
  /// there are no steps to observe.
  virtual bool observeSteps(std::function<bool(const SimState&)> observer) {
    (void)observer;
    return false;
  }
  /// Whether `point` lies inside an obstacle now (a goal there can only be approached).
  [[nodiscard]] virtual bool insideObstacle(const core::Vec2& point) const {
    (void)point;
    return false;
  }
  /// Where obstacle `index` (a Contact's) was written ("file:line"); empty when unknown.
  [[nodiscard]] virtual std::string obstacleSource(int index) const {
    (void)index;
    return {};
  }
  /// The world's obstacles, for views; null where the shapes are not known here.
  [[nodiscard]] virtual const World* world() const { return nullptr; }
};

/// What a backend is, for its whole life.
struct BackendTraits {
  /// nextFrame() waits for the wall clock (a real or remote robot) rather than computing the
  /// next frame at once (a simulator, a log replayed as fast as possible).
  bool real_time = false;
  /// A recorded drive played back: the end of its frames is the drive's end, not a failure.
  bool replay = false;
};

/// A robot the planner drives: the simulator, a UDP robot, a log replay. The runner and the
/// studio talk only to this interface: frames in, commands out, stops. What only a simulation
/// knows is the optional groundTruth(); a backend without one is judged from its odometry,
/// once a frame.
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  /// A short name for status lines ("simulator", "udp 10.0.0.2:5600").
  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual BackendTraits traits() const { return {}; }
  /// Waits for the next scan (a simulator advances its clock to it) and fills `frame`; false
  /// when no more will come (the drive ended, the link closed, the log is over).
  virtual bool nextFrame(SensorFrame& frame) = 0;
  /// Why nextFrame() returned false, when it was a failure or the log's end.
  [[nodiscard]] virtual std::string error() const { return {}; }
  /// The velocity set-point from now until the next one.
  virtual void sendCommand(const core::Command& command) = 0;
  /// The set-point in force now (after the base's limits where the backend knows them).
  [[nodiscard]] virtual core::Command command() const = 0;
  /// Stops the robot: a zero command now, whatever comes after.
  virtual void stop() = 0;
  /// Stops the robot and keeps it stopped, whatever comes, until releaseEmergency(): a robot
  /// that latches one itself (over a link) is told to; others are stopped here.
  virtual void emergencyStop() { stop(); }
  virtual void releaseEmergency() {}
  /// Time beyond one planner cycle before a command acts: a link's round trip and a remote
  /// robot's watchdog (it changes as they are measured). The planner's reaction time is raised
  /// to it.
  [[nodiscard]] virtual double reactionAllowance() const { return 0.0; }
  /// The ground truth, where there is one (a simulator, here or at the far end of a link); null
  /// for a real robot. Owned by the backend and valid as long as it is.
  [[nodiscard]] virtual GroundTruth* groundTruth() { return nullptr; }
};

}  // namespace colav::sim
