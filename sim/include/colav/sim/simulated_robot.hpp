#pragma once

#include <functional>
#include <string_view>

#include "colav/core/geometry.hpp"
#include "colav/sim/laser.hpp"
#include "colav/sim/robot_backend.hpp"
#include "colav/sim/robot_model.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/world.hpp"

namespace colav::sim {

/// The ground truth after one simulation step, as only the simulator knows it.
struct SimState {
  double t_s = 0.0;
  core::Pose2 pose;          ///< true pose
  core::Velocity velocity;   ///< true velocity, robot frame
  core::Command command;     ///< the set-point being followed (after the base's limits)
  double clearance_m = 0.0;  ///< footprint to the nearest obstacle (+inf: none near)
  bool collided = false;     ///< the footprint touches or overlaps an obstacle
};

/// The simulator as a robot backend: the scenario's world, robot and laser, stepped at a fixed
/// step in simulated time (as fast as the machine allows), a scan at the laser's rate. The same
/// scenario gives the same run, bit for bit.
class SimulatedRobot final : public RobotBackend {
 public:
  static constexpr double kDefaultStepS = 0.01;

  explicit SimulatedRobot(const Scenario& scenario, double step_s = kDefaultStepS);

  [[nodiscard]] std::string_view name() const override { return "simulator"; }
  bool nextFrame(SensorFrame& frame) override;
  void sendCommand(const core::Command& command) override { model_.setCommand(command); }
  void stop() override { model_.setCommand({}); }

  /// Called after every step; returning false ends the drive (nextFrame then returns false).
  void setStepObserver(std::function<bool(const SimState&)> observer) {
    observer_ = std::move(observer);
  }

  [[nodiscard]] const SimState& state() const { return state_; }
  [[nodiscard]] double minClearance() const { return min_clearance_; }
  [[nodiscard]] bool collided() const { return collided_; }
  [[nodiscard]] const World& world() const { return world_; }
  [[nodiscard]] const RobotModel& model() const { return model_; }
  [[nodiscard]] double stepSeconds() const { return step_s_; }

 private:
  void measure();

  World world_;
  RobotModel model_;
  Laser laser_;
  core::Footprint footprint_;
  double step_s_;
  double scan_period_s_;
  long step_ = 0;
  long scans_ = 0;
  bool ended_ = false;
  SimState state_;
  double min_clearance_;
  bool collided_ = false;
  std::function<bool(const SimState&)> observer_;
};

}  // namespace colav::sim
