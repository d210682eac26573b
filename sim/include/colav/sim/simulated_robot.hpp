#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "colav/core/geometry.hpp"
#include "colav/sim/laser.hpp"
#include "colav/sim/robot_backend.hpp"
#include "colav/sim/robot_model.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/world.hpp"

namespace colav::sim {

/// The simulator as a robot backend: the scenario's world, robot and laser, stepped at a fixed
/// step in simulated time (as fast as the machine allows), a scan at the laser's rate. The same
/// scenario gives the same run, bit for bit.
class SimulatedRobot final : public RobotBackend, public GroundTruth {
 public:
  static constexpr double kDefaultStepS = 0.01;

  explicit SimulatedRobot(const Scenario& scenario, double step_s = kDefaultStepS);

  [[nodiscard]] std::string_view name() const override { return "simulator"; }
  bool nextFrame(SensorFrame& frame) override;
  void sendCommand(const core::Command& command) override { model_.setCommand(command); }
  void stop() override { model_.setCommand({}); }
  [[nodiscard]] core::Command command() const override { return model_.command(); }
  [[nodiscard]] GroundTruth* groundTruth() override { return this; }

  // The ground truth.
  [[nodiscard]] bool sawCollision() const override { return collided_; }
  [[nodiscard]] double minClearance() const override { return min_clearance_; }
  [[nodiscard]] std::optional<SimState> truth() const override { return state_; }
  /// The first contact with an obstacle, once there was one.
  [[nodiscard]] std::optional<Contact> contact() const override { return contact_; }
  /// Also goes on after the previous observer ended the drive (a new goal after the end).
  bool observeSteps(std::function<bool(const SimState&)> observer) override {
    observer_ = std::move(observer);
    ended_ = false;
    return true;
  }
  [[nodiscard]] bool insideObstacle(const core::Vec2& point) const override {
    return world_.contains(point);
  }
  [[nodiscard]] std::string obstacleSource(int index) const override;
  [[nodiscard]] const World* world() const override { return &world_; }

  /// Step by step, for a robot that runs in real time (colav-robot): one step of the simulation
  /// (false once the observer ended it); whether a scan is due now; and taking it.
  bool stepOnce();
  [[nodiscard]] bool scanDue() const;
  void takeScan(SensorFrame& frame);

  [[nodiscard]] const SimState& state() const { return state_; }
  [[nodiscard]] bool collided() const { return collided_; }
  [[nodiscard]] const RobotModel& model() const { return model_; }
  [[nodiscard]] double stepSeconds() const { return step_s_; }

 private:
  void measure();
  void noteContact();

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
  std::optional<Contact> contact_;
  std::function<bool(const SimState&)> observer_;
};

}  // namespace colav::sim
