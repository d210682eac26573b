// colav-robot: a robot on the link. It runs the scenario's simulator in real time behind the
// robot side of the protocol (core/link/PROTOCOL.md) and its safety rules, for trying the link
// without hardware, and as the example of how to port the robot side to a real base: hand every
// datagram to link::RobotLink, apply its control() to the motors each step, publish the scans.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "colav/sim/robot_node.hpp"
#include "colav/sim/scenario.hpp"
#include "robot_cli.hpp"

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app;
  colav::sim::RobotCliOptions o;
  colav::sim::addRobotOptions(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the error
    return code == 0 ? 0 : 2;      // a usage error is bad input
  }

  auto scenario = colav::sim::loadScenario(o.scenario_file);
  if (!scenario) {
    std::fprintf(stderr, "colav-robot: %s\n", scenario.error().message.c_str());
    return 2;
  }
  colav::sim::RobotNodeOptions options;
  options.robot_id = o.robot_id;
  options.watchdog_s = o.watchdog_s;
  options.control_timeout_s = o.control_timeout_s;
  if (!o.key_file.empty()) {
    std::string why;
    options.key = colav::link::readKeyFile(o.key_file, &why);
    if (!options.key) {
      std::fprintf(stderr, "colav-robot: %s\n", why.c_str());
      return 2;
    }
  }
  const std::string address = !o.bind.empty() ? o.bind : options.key ? "any" : "loopback";
  auto bound = colav::sim::bindUdp(address, o.port);
  if (!bound) {
    std::fprintf(stderr, "colav-robot: %s\n", bound.error().message.c_str());
    return 2;
  }
  std::printf("port %d\n", bound->port);
  std::fflush(stdout);
  if (!options.key) {
    std::fprintf(stderr,
                 "colav-robot: warning: no --key: the link is not authenticated. Whoever can "
                 "reach %s port %d can read the robot's scans and odometry (eavesdropping), drive "
                 "it as the operator in control by copying its session (hijack), make the robot "
                 "refuse the real operator's commands (lockout), and send the operator false "
                 "scans. Use --key on a network you do not own alone.\n",
                 address.c_str(), bound->port);
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  colav::sim::RobotNode node(scenario.value(), options, *bound->transport);
  if (o.log) {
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
