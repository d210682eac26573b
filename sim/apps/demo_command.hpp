#pragma once

#include "params_options.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim demo` was asked to do.
struct DemoOptions {
  ParamOptions params;
  double duration_s = 40.0;
  bool quiet = false;
  bool verbose = false;
};

/// Adds the `demo` subcommand: the planner drives a robot through a built-in office corridor
/// (a hallway, a door, a few obstacles) in closed loop and says what it decided.
CLI::App* addDemoCommand(CLI::App& app, DemoOptions& options);

/// Runs the demo; returns 0 when the goal was reached without touching anything, 1 when not,
/// 2 for bad input.
int runDemoCommand(const DemoOptions& options);

}  // namespace colav::sim
