#pragma once

#include <filesystem>

#include "params_options.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim demo` was asked to do.
struct DemoOptions {
  ParamOptions params;
  std::filesystem::path scenario;  ///< empty: the default scenario (office.yaml)
  bool quiet = false;
  bool verbose = false;
};

/// Adds the `demo` subcommand: the planner drives the default scenario (an office floor, room
/// to room through doors) in the simulator and prints what it decides as it goes.
CLI::App* addDemoCommand(CLI::App& app, DemoOptions& options);

/// Runs the demo; returns 0 when the goal was reached without touching anything, 1 when not,
/// 2 for bad input.
int runDemoCommand(const DemoOptions& options);

}  // namespace colav::sim
