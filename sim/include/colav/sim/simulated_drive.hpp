#pragma once

#include <memory>

#include "colav/core/params.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/simulated_robot.hpp"

namespace colav::sim {

/// A drive of a scenario in the simulator: the session on the SimulatedRobot it made, and that
/// robot, for views and tests that look at the truth behind the drive.
class SimulatedDrive final : public DriveSession {
 public:
  /// Checks `params` against the robot; a problem ends the drive at once with outcome error.
  SimulatedDrive(const Scenario& scenario, const core::Params& params, RunHooks hooks = {});

  [[nodiscard]] const SimulatedRobot& simulator() const { return simulator_; }

 private:
  SimulatedDrive(const Scenario& scenario, std::unique_ptr<SimulatedRobot> robot,
                 const core::Params& params, RunHooks hooks);
  /// `robot` is the one `owned` points to (the session takes `owned`).
  SimulatedDrive(const SimulatedRobot& robot, std::unique_ptr<SimulatedRobot>&& owned,
                 const Scenario& scenario, const core::Params& params, RunHooks hooks);

  const SimulatedRobot& simulator_;
};

/// Drives `scenario` in the simulator with `params` (usually scenario.params plus overrides),
/// as fast as the machine allows, and reports how it went. Never throws.
[[nodiscard]] RunReport runScenario(const Scenario& scenario, const core::Params& params,
                                    const RunHooks& hooks = {});

}  // namespace colav::sim
