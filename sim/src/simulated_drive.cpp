#include "colav/sim/simulated_drive.hpp"

#include <chrono>
#include <utility>

namespace colav::sim {

SimulatedDrive::SimulatedDrive(const Scenario& scenario, const core::Params& params,
                               RunHooks hooks)
    : SimulatedDrive(scenario, std::make_unique<SimulatedRobot>(scenario), params,
                     std::move(hooks)) {}

SimulatedDrive::SimulatedDrive(const Scenario& scenario, std::unique_ptr<SimulatedRobot> robot,
                               const core::Params& params, RunHooks hooks)
    : SimulatedDrive(*robot, std::move(robot), scenario, params, std::move(hooks)) {}

SimulatedDrive::SimulatedDrive(const SimulatedRobot& robot,
                               std::unique_ptr<SimulatedRobot>&& owned, const Scenario& scenario,
                               const core::Params& params, RunHooks hooks)
    : DriveSession(scenario, std::move(owned), params, std::move(hooks)), simulator_(robot) {}

RunReport runScenario(const Scenario& scenario, const core::Params& params, const RunHooks& hooks) {
  const auto wall_start = std::chrono::steady_clock::now();
  SimulatedDrive drive(scenario, params, hooks);
  while (drive.cycle()) {
  }
  RunReport r = drive.report();
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

}  // namespace colav::sim
