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
  app.add_option("--foxglove", o.foxglove_port,
                 "Serve a live view on this port (0: any free one) over the Foxglove WebSocket "
                 "protocol (Foxglove's and Lichtblick's \"Foxglove WebSocket\" connection): the "
                 "robot's scans, transforms and pose, and the grid and paths of a planner the "
                 "robot runs on its own scans; a Twist on /cmd_vel (Foxglove's Teleop panel) "
                 "drives the robot while no operator on the link is in control, capped by that "
                 "planner's braking checks and the robot's limits, stopped 0.25 s after the last. "
                 "The protocol has NO authentication: whoever reaches the port sees the robot "
                 "and can drive it")
      ->check(wholeIn(0, 65535));
  app.add_option("--foxglove-host", o.foxglove_host,
                 "The address the live view listens on (0.0.0.0: every interface, open to the "
                 "network with no authentication)")
      ->capture_default_str();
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
      doorway + " --port 0 --key robot.key --watchdog 0.5\n"
      "  colav-robot " +
      doorway + " --port 5600 --foxglove 8765   # then Foxglove: ws://127.0.0.1:8765");
  checkEveryOption(app);  // last: every option above, NaN, infinity and empty values refused
}

}  // namespace colav::sim
