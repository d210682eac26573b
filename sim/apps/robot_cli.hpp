#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace colav::sim {

/// What colav-robot was asked to do.
struct RobotCliOptions {
  std::string scenario_file;
  std::string key_file;
  std::string bind;  ///< empty: "any" with a key, else "loopback"
  int port = 0;
  std::uint32_t robot_id = 1;
  double watchdog_s = 0.3;
  double control_timeout_s = 1.0;
  bool log = false;
  int foxglove_port = -1;  ///< serve a live view (Foxglove WebSocket) on this port; -1: none
  std::string foxglove_host = "127.0.0.1";
};

/// Registers colav-robot's options, version and help footer on `app` (the program and the test
/// of its --help share it).
void addRobotOptions(CLI::App& app, RobotCliOptions& options);

}  // namespace colav::sim
