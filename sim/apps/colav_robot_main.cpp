// colav-robot: a robot on the link. It runs the scenario's simulator in real time behind the
// robot side of the protocol (core/link/PROTOCOL.md) and its safety rules, for trying the link
// without hardware, and as the example of how to port the robot side to a real base: hand every
// datagram to link::RobotLink, apply its control() to the motors each step, publish the scans.
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <vector>

#include "colav/sim/foxglove_server.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/robot_node.hpp"
#include "colav/sim/scenario.hpp"
#include "robot_cli.hpp"

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

/// A Twist a live-view client published on /cmd_vel (Foxglove's Teleop panel): linear.x,
/// linear.y and angular.z (an axis left out is 0); anything else is no Twist.
std::optional<colav::core::Command> twistOf(const std::string& topic, const std::string& text) {
  if (topic != "/cmd_vel") return std::nullopt;
  const auto j = nlohmann::json::parse(text, nullptr, false);
  const auto number = [&j](const char* part, const char* axis) -> std::optional<double> {
    if (!j.is_object() || !j.contains(part) || !j[part].is_object()) return std::nullopt;
    const auto it = j[part].find(axis);
    if (it == j[part].end()) return 0.0;
    if (!it->is_number() || !std::isfinite(it->get<double>())) return std::nullopt;
    return it->get<double>();
  };
  const auto v = number("linear", "x"), vy = number("linear", "y"), omega = number("angular", "z");
  if (!v || !vy || !omega) return std::nullopt;
  return colav::core::Command{*v, *vy, *omega};
}

/// The live view (--foxglove): the channels of a recording, made from the robot's own scans by
/// the node's planner (RobotNode::watch), served as they come; Twists on /cmd_vel to the node.
struct LiveView {
  std::unique_ptr<colav::sim::Recorder> recorder;  ///< no file: its messages go to the server
  std::unique_ptr<colav::sim::FoxgloveServer> server;
};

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
  LiveView live;
  if (o.foxglove_port >= 0) {
    // The wall clock at the robot's time 0 (the node's clock starts now), for the clients
    // (serverInfo metadata stamp_zero_unix_ns): messages are stamped with the robot's time.
    const auto unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::system_clock::now().time_since_epoch());
    struct Early {
      std::uint16_t channel;
      std::uint64_t t;
      std::string data;
    };
    auto early = std::make_shared<std::vector<Early>>();  // before the server is up
    auto slot = std::make_shared<colav::sim::FoxgloveServer*>(nullptr);
    std::ifstream text_in(o.scenario_file);
    const std::string text((std::istreambuf_iterator<char>(text_in)),
                           std::istreambuf_iterator<char>());
    auto r = colav::sim::Recorder::create(
        {}, scenario->name, text, "colav-robot",
        [slot, early](std::uint16_t channel, std::uint64_t t, const std::string& data) {
          if (*slot != nullptr) {
            (*slot)->publish(channel, t, data);
          } else {
            early->push_back({channel, t, data});
          }
        });
    if (!r) {
      std::fprintf(stderr, "colav-robot: %s\n", r.error().message.c_str());
      return 2;
    }
    live.recorder = std::move(r.value());
    std::vector<colav::sim::LiveChannel> channels;
    for (const colav::sim::RecordedChannel& c : live.recorder->channels()) {
      channels.push_back({c.id, c.topic, c.schema_name, c.schema});
    }
    auto s = colav::sim::FoxgloveServer::start(
        o.foxglove_host, static_cast<std::uint16_t>(o.foxglove_port), std::move(channels),
        "colav-robot " + scenario->name, static_cast<std::uint64_t>(unix_ns.count()),
        [&node](const std::string& topic, const std::string&, const std::string& json) {
          if (const auto twist = twistOf(topic, json)) node.teleop(*twist);
        });
    if (!s) {
      std::fprintf(stderr, "colav-robot: %s\n", s.error().message.c_str());
      return 2;
    }
    live.server = std::move(s.value());
    *slot = live.server.get();
    for (const Early& e : *early) live.server->publish(e.channel, e.t, e.data);
    early->clear();
    node.watch([rec = live.recorder.get()](const colav::sim::CycleRecord& c) { rec->cycle(c); });
    std::fprintf(stderr,
                 "colav-robot: live view on ws://%s:%u (Foxglove WebSocket; no authentication: "
                 "whoever can reach it sees the robot and can drive it with a Twist on /cmd_vel)\n",
                 o.foxglove_host.c_str(), static_cast<unsigned>(live.server->port()));
  }
  if (o.log) {
    node.setLog([](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    });
  }
  node.serve(g_stop);
  if (live.server) {
    (void)live.recorder->close(nullptr);  // no file: nothing to fail
    std::fprintf(stderr,
                 "colav-robot: live view: %llu messages sent, %llu dropped (queue full), %llu "
                 "dropped (a client too slow)\n",
                 static_cast<unsigned long long>(live.server->sent()),
                 static_cast<unsigned long long>(live.server->droppedQueued()),
                 static_cast<unsigned long long>(live.server->droppedSlowClient()));
    live.server.reset();  // the clients told the robot stopped, before the node goes
  }
  const auto& c = node.link().counters();
  std::fprintf(stderr, "colav-robot: stopped; %llu datagrams accepted, %llu refused\n",
               static_cast<unsigned long long>(c.accepted),
               static_cast<unsigned long long>(c.refused()));
  return 0;
}
