// colav-sim: the command-line runner. Each subcommand lives in apps/<name>_command.{hpp,cpp}
// and provides add<Name>Command (registers its options) and run<Name>Command (returns the exit
// code).
#include <CLI/CLI.hpp>

#include <string>

#include "colav/core/version.hpp"
#include "batch_command.hpp"
#include "demo_command.hpp"
#include "export_command.hpp"
#include "params_options.hpp"
#include "pathfind_command.hpp"
#include "replan_command.hpp"
#include "run_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "colav-sim: runs the colav collision-avoidance planner on benchmarks and "
      "simulated worlds"};
  app.set_version_flag("--version", std::string("colav-sim ") + colav::kVersion);
  app.require_subcommand(1);

  // Subcommands: register each here...
  colav::sim::PathfindOptions pathfind;
  CLI::App* pathfind_cmd = colav::sim::addPathfindCommand(app, pathfind);
  colav::sim::DemoOptions demo;
  CLI::App* demo_cmd = colav::sim::addDemoCommand(app, demo);
  colav::sim::RunOptions run;
  CLI::App* run_cmd = colav::sim::addRunCommand(app, run);
  colav::sim::BatchOptions batch;
  CLI::App* batch_cmd = colav::sim::addBatchCommand(app, batch);
  colav::sim::ReplanOptions replan;
  CLI::App* replan_cmd = colav::sim::addReplanCommand(app, replan);
  colav::sim::ExportOptions export_options;
  CLI::App* export_cmd = colav::sim::addExportCommand(app, export_options);
  colav::sim::ParamOptions params;
  CLI::App* params_cmd = colav::sim::addParamsCommand(app, params);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the error
    return code == 0 ? 0 : 2;      // a usage error is bad input
  }

  // ...and dispatch to it here.
  if (pathfind_cmd->parsed()) return colav::sim::runPathfindCommand(pathfind);
  if (demo_cmd->parsed()) return colav::sim::runDemoCommand(demo);
  if (run_cmd->parsed()) return colav::sim::runRunCommand(run);
  if (batch_cmd->parsed()) return colav::sim::runBatchCommand(batch);
  if (params_cmd->parsed()) return colav::sim::runParamsCommand(params);
  if (replan_cmd->parsed()) return colav::sim::runReplanCommand(replan);
  if (export_cmd->parsed()) return colav::sim::runExportCommand(export_options);
  return 2;
}
