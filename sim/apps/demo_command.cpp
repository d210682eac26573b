#include "demo_command.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>

#include "colav/sim/resources.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "help_examples.hpp"
#include "scenario_setup.hpp"

namespace colav::sim {

CLI::App* addDemoCommand(CLI::App& app, DemoOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Drive the default scenario (an office floor, room to room through doors) in the simulator "
      "and print the planner's decisions");
  addParamOptions(*cmd, o.params);
  cmd->add_option("--scenario", o.scenario, "Another scenario to show (default: office.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--quiet", o.quiet, "Print only the summary");
  cmd->add_flag("--verbose", o.verbose, "Print every cycle, with what the searches did");
  cmd->footer(
      "Exit status: 0 goal reached without a collision, 1 not reached or collided, 2 bad input.\n"
      "Examples:\n"
      "  colav-sim demo --set l_sec=0.1 --set k_v=1.0\n"
      "  colav-sim demo --scenario " + exampleResource("scenarios/doorway.yaml") + " --verbose");
  return cmd;
}

int runDemoCommand(const DemoOptions& o) {
  const std::filesystem::path file = o.scenario.empty() ? defaultScenario() : o.scenario;
  const auto setup = loadRunSetup(file, o.params);
  if (!setup) {
    std::fprintf(stderr, "colav-sim demo: %s\n", setup.error().message.c_str());
    return 2;
  }
  const Scenario& s = setup->scenario;
  RunHooks hooks;
  int cycle = 0;
  if (!o.quiet) {
    std::printf(
        "colav-sim demo: %s (%s)\n  a %.3f x %.3f m %s robot, %d-beam %.0f-degree laser, from "
        "(%.1f, %.1f) to (%.1f, %.1f); every %s cycle:\n",
        s.name.c_str(), file.c_str(), s.robot.length_m, s.robot.width_m,
        s.robot.drive == core::DriveType::kOmni ? "omni" : "differential", s.laser.beams,
        s.laser.fov_rad * 180.0 / M_PI, s.robot.start.x, s.robot.start.y, s.goal.position.x(),
        s.goal.position.y(), o.verbose ? "" : "fifth");
    printCycleHeader();
    hooks.on_cycle = [&](const SensorFrame& f, const core::StepResult& r) {
      if (o.verbose || cycle++ % 5 == 0) printCycle(f, r, o.verbose);
    };
  }
  const RunReport report = runScenario(s, setup->params, hooks);
  if (report.outcome == RunOutcome::kError) {
    std::fprintf(stderr, "colav-sim demo: %s\n", report.message.c_str());
    return 2;
  }
  std::printf("%s\n", summaryLine(report).c_str());
  std::printf("colav-sim demo: %s\n", report.metExpectation()
                                          ? "reached the goal without touching anything"
                                          : "did NOT reach the goal cleanly");
  return report.metExpectation() ? 0 : 1;
}

}  // namespace colav::sim
