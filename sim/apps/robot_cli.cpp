#include "robot_cli.hpp"

#include "cli_checks.hpp"
#include "colav/core/version.hpp"
#include "help_examples.hpp"

namespace colav::sim {

void addRobotOptions(CLI::App& app, RobotCliOptions& o) {
  app.name("colav-robot");
  app.description("colav-robot: a simulated robot on the colav UDP link");
  app.add_option("scenario", o.scenario_file, "Scenario file: the world, the robot and its laser")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--port", o.port, "UDP port to serve on (0: a free one; printed first)")
      ->required()
      ->check(wholeIn(0, 65535));
  app.add_option("--key", o.key_file, "Pre-shared key file: accept only authenticated commands")
      ->check(CLI::ExistingFile);
  app.add_option("--bind", o.bind,
                 "Address to listen on: 'loopback', 'any', or an address of this machine "
                 "(default: 'any' with --key, else 'loopback': an unkeyed robot is open to "
                 "whoever can reach it)");
  app.add_option("--robot-id", o.robot_id, "This robot's id on the link")
      ->check(wholeIn(0, kMaxRobotId))
      ->capture_default_str();
  app.add_option("--watchdog", o.watchdog_s,
                 "Seconds without a valid command before braking to a stop")
      ->check(finiteIn(0.02, 5.0, "seconds"))
      ->capture_default_str();
  app.add_option("--control-timeout", o.control_timeout_s,
                 "Seconds an operator may be quiet before another may take control")
      ->check(finiteIn(0.1, 60.0, "seconds"))
      ->capture_default_str();
  app.add_flag("--log", o.log, "Print changes of state (stops, refusals) as they happen");
  app.set_version_flag("--version", std::string("colav-robot ") + colav::kVersion);
  const std::string doorway = exampleResource("scenarios/doorway.yaml");
  app.footer(
      "Runs the scenario's simulator in real time behind the robot side of the link (the "
      "protocol, the watchdog and the safety rules) until stopped. Prints 'port N' on its first "
      "line. Stops on SIGINT or SIGTERM.\n\n"
      "Exit status: 0 stopped by SIGINT or SIGTERM (or --help, --version), 2 bad input (the "
      "command line, the scenario, the key file, a port it cannot bind).\n"
      "\nExamples:\n"
      "  colav-robot " +
      doorway +
      " --port 5600 --log &\n"
      "  colav-sim run " +
      doorway +
      " --robot udp://127.0.0.1:5600\n"
      "  head -c 32 /dev/urandom > robot.key; colav-robot " +
      doorway + " --port 0 --key robot.key --watchdog 0.5");
  checkEveryOption(app);  // last: every option above, NaN, infinity and empty values refused
}

}  // namespace colav::sim
