#pragma once

#include <string_view>

#include "colav/core/types.hpp"

namespace colav::sim {

/// What a robot reports once per scan: the scan, the odometry pose and the measured velocity
/// (robot frame), stamped with the robot's time when the scan was taken.
struct SensorFrame {
  double stamp_s = 0.0;
  core::LaserScan scan;
  core::Pose2 pose;
  core::Velocity velocity;
};

/// A robot the planner drives: the simulator here, a UDP robot and a log replay later. The
/// runner and the studio talk only to this interface.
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
};

}  // namespace colav::sim
