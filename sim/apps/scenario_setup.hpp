#pragma once

#include <filesystem>
#include <string>

#include "colav/core/params.hpp"
#include "colav/core/result.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/scenario.hpp"
#include "params_options.hpp"

namespace colav::sim {

/// A scenario ready to drive: the file read, and its parameters resolved.
struct RunSetup {
  Scenario scenario;
  core::Params params;
};

/// Reads the scenario, then resolves the parameters over the scenario's (--params, then each
/// --set) and checks them against the robot; fills in the reference path length from
/// `path_lengths` or from a path_lengths.txt beside a barn_NNN file when the scenario has none.
[[nodiscard]] Result<RunSetup> loadRunSetup(const std::filesystem::path& scenario_file,
                                            const ParamOptions& params,
                                            const std::filesystem::path& path_lengths = {});

/// The column heads of printCycle.
void printCycleHeader();
/// One cycle as a table row: time, pose, command, outcome, path, stage times; `verbose` adds a
/// second line with what the searches did.
void printCycle(const SensorFrame& frame, const core::StepResult& result, bool verbose);

/// One line a person reads: "doorway: reached in 7.9 s, 10.4 m, clearance 0.12 m, ...".
[[nodiscard]] std::string summaryLine(const RunReport& report);

}  // namespace colav::sim
