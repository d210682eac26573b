#pragma once

#include "colav/core/types.hpp"
#include "colav/sim/scenario.hpp"

namespace colav::sim {

/// The simulated base: a differential drive or an omni base that follows velocity set-points
/// within its velocity, wheel and acceleration limits, integrated exactly over fixed steps.
class RobotModel {
 public:
  explicit RobotModel(const RobotSpec& spec);

  void reset(const core::Pose2& pose);
  /// The set-point from now on; a non-finite command is taken as zero (the base stops).
  void setCommand(const core::Command& command);
  /// Moves the velocity towards the set-point within the acceleration limits, then drives at it
  /// for `dt_s` along the exact arc.
  void step(double dt_s);

  [[nodiscard]] const core::Pose2& pose() const { return pose_; }
  [[nodiscard]] const core::Velocity& velocity() const { return velocity_; }
  [[nodiscard]] const core::Command& command() const { return command_; }
  [[nodiscard]] const RobotSpec& spec() const { return spec_; }

  /// The set-point the base can follow: `command` within the speed and wheel limits.
  [[nodiscard]] core::Command limited(const core::Command& command) const;

 private:
  RobotSpec spec_;
  core::Pose2 pose_;
  core::Velocity velocity_;
  core::Command command_;
};

}  // namespace colav::sim
