#pragma once

#include <memory>
#include <string>

#include "colav/sim/recording.hpp"
#include "colav/sim/robot_backend.hpp"
#include "colav/sim/scenario.hpp"

namespace colav::sim {

/// A recorded drive as a robot backend: frames are the recorded scans, poses and velocities in
/// order; the commands the planner sends now are kept (the "what if"), and move nothing: the
/// robot goes where it went. The end of the recording ends the drive.
class ReplayRobot final : public RobotBackend {
 public:
  ReplayRobot(std::shared_ptr<const Recording> recording, std::string name);

  [[nodiscard]] std::string_view name() const override { return name_; }
  [[nodiscard]] BackendTraits traits() const override {
    return {.real_time = false, .replay = true};
  }
  bool nextFrame(SensorFrame& frame) override;
  void sendCommand(const core::Command& command) override { command_ = command; }
  void stop() override { command_ = {}; }
  [[nodiscard]] core::Command command() const override { return command_; }
  [[nodiscard]] std::string error() const override;

  /// The recorded cycle of the last frame given (null before the first).
  [[nodiscard]] const RecordedCycle* current() const;
  [[nodiscard]] int index() const { return next_ - 1; }
  [[nodiscard]] const Recording& recording() const { return *recording_; }

 private:
  std::shared_ptr<const Recording> recording_;
  std::string name_;
  int next_ = 0;
  core::Command command_;
};

/// The scenario to judge a replay by: the recorded one when it was recorded (and still reads),
/// else one made for it (the last target as the goal, the recording's span as the time allowed).
[[nodiscard]] Scenario replayScenario(const Recording& recording);

}  // namespace colav::sim
