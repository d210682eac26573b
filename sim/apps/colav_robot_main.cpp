// colav-robot: a robot on the link. It runs the scenario's simulator in real time behind the
// robot side of the protocol (core/link/PROTOCOL.md) and its safety rules, for trying the link
// without hardware, and as the example of how to port the robot side to a real base: hand every
// datagram to link::RobotLink, apply its control() to the motors each step, publish the scans.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "colav/core/version.hpp"
#include "colav/sim/robot_node.hpp"
#include "colav/sim/scenario.hpp"

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"colav-robot: a simulated robot on the colav UDP link"};
  std::string scenario_file, key_file;
  int port = 0;
  std::uint32_t robot_id = 1;
  double watchdog_s = 0.3;
  double control_timeout_s = 1.0;
  bool log = false;
  app.add_option("scenario", scenario_file, "Scenario file: the world, the robot and its laser")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--port", port, "UDP port to serve on (0: a free one; printed first)")
      ->required()
      ->check(CLI::Range(0, 65535));
  app.add_option("--key", key_file, "Pre-shared key file: accept only authenticated commands")
      ->check(CLI::ExistingFile);
  app.add_option("--robot-id", robot_id, "This robot's id on the link")->capture_default_str();
  app.add_option("--watchdog", watchdog_s,
                 "Seconds without a valid command before braking to a stop")
      ->check(CLI::Range(0.02, 5.0))
      ->capture_default_str();
  app.add_option("--control-timeout", control_timeout_s,
                 "Seconds an operator may be quiet before another may take control")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  app.add_flag("--log", log, "Print changes of state (stops, refusals) as they happen");
  app.set_version_flag("--version", std::string("colav-robot ") + colav::kVersion);
  app.footer("Prints 'port N' on its first line. Stops on SIGINT or SIGTERM.");
  CLI11_PARSE(app, argc, argv);

  auto scenario = colav::sim::loadScenario(scenario_file);
  if (!scenario) {
    std::fprintf(stderr, "colav-robot: %s\n", scenario.error().message.c_str());
    return 2;
  }
  colav::sim::RobotNodeOptions options;
  options.robot_id = robot_id;
  options.watchdog_s = watchdog_s;
  options.control_timeout_s = control_timeout_s;
  if (!key_file.empty()) {
    std::string why;
    options.key = colav::link::readKeyFile(key_file, &why);
    if (!options.key) {
      std::fprintf(stderr, "colav-robot: %s\n", why.c_str());
      return 2;
    }
  }
  auto bound = colav::sim::bindUdp(port);
  if (!bound) {
    std::fprintf(stderr, "colav-robot: %s\n", bound.error().message.c_str());
    return 2;
  }
  std::printf("port %d\n", bound->port);
  std::fflush(stdout);
  if (!options.key) {
    std::fprintf(stderr,
                 "colav-robot: warning: no --key: anyone on the network can drive this robot\n");
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  colav::sim::RobotNode node(scenario.value(), options, *bound->transport);
  if (log) {
    node.setLog([](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    });
  }
  node.serve(g_stop);
  const auto& c = node.link().counters();
  std::fprintf(stderr, "colav-robot: stopped; %llu datagrams accepted, %llu refused\n",
               static_cast<unsigned long long>(c.accepted),
               static_cast<unsigned long long>(c.refused()));
  return 0;
}
