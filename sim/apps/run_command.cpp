#include "run_command.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <thread>
#include <vector>

#include "colav/sim/foxglove_server.hpp"
#include "colav/sim/link_robot.hpp"
#include "colav/sim/live_teleop.hpp"
#include "colav/sim/output_file.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/report.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "colav/sim/scenario.hpp"
#include "cli_checks.hpp"
#include "help_examples.hpp"
#include "scenario_setup.hpp"

namespace colav::sim {

CLI::App* addRunCommand(CLI::App& app, RunOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "run", "Drive one scenario in the simulator, as fast as the machine allows, and report");
  cmd->add_option("scenario", o.scenario, "Scenario file (YAML, see SCENARIO.md)")
      ->required()
      ->check(CLI::ExistingFile);
  addParamOptions(*cmd, o.params);
  cmd->add_option("--report", o.report, "Write the run report (JSON) here; - for stdout");
  cmd->add_option("--trace", o.trace,
                  "Write the true pose and velocity at every simulation step (CSV: "
                  "t,x,y,yaw,v,omega)");
  cmd->add_option("--path-lengths", o.path_lengths,
                  "Reference path lengths for the BARN score (default: path_lengths.txt beside "
                  "a barn_NNN scenario)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--record", o.record,
                  "Record the drive (MCAP with JSON messages: scans, poses, every cycle, the "
                  "parameters as they change; Foxglove and PlotJuggler open it)");
  cmd->add_option("--robot", o.robot,
                  "Drive the robot at udp://HOST:PORT (colav-robot, or a real one) instead of the "
                  "simulator: the scenario gives the goal, parameters and limits")
      ->check(udpAddress());
  cmd->add_option("--key", o.key, "Pre-shared key file: authenticate the link (HMAC-SHA256)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--robot-id", o.robot_id, "The robot's id on the link")
      ->check(wholeIn(0, kMaxRobotId))
      ->capture_default_str();
  cmd->add_option("--foxglove", o.foxglove_port,
                  "Serve a live view on this port (0: any free one) over the Foxglove WebSocket "
                  "protocol (Foxglove's and Lichtblick's \"Foxglove WebSocket\" connection): the "
                  "channels a recording has, as the drive makes them, the simulator driving in "
                  "real time; a Twist on /cmd_vel (Foxglove's Teleop panel) drives the simulated "
                  "robot, capped by the planner's braking checks, stopped 0.25 s after the last. "
                  "The protocol has NO authentication: whoever reaches the port sees the drive "
                  "and can steer the simulated robot")
      ->check(wholeIn(0, 65535));
  cmd->add_option("--foxglove-host", o.foxglove_host,
                  "The address the live view listens on (0.0.0.0: every interface, open to the "
                  "network with no authentication)")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", o.quiet, "Print nothing but errors");
  cmd->add_flag("-v,--verbose", o.verbose,
                "Print every cycle: pose, command, outcome, path and what the searches did");
  cmd->footer(
      "Parameters: the defaults, then the scenario's robot and params:, then --params, then each "
      "--set.\n"
      "Exit status: 0 when the drive met the scenario's expectation (reached without a "
      "collision, or the expected stuck), 1 when not, 2 for bad input.\n"
      "Examples:\n"
      "  colav-sim run " + exampleResource("scenarios/doorway.yaml") +
      " --set l_sec=0.08 --report r.json --trace t.csv\n"
      "  colav-robot " + exampleResource("scenarios/doorway.yaml") + " --port 5600 &\n"
      "  colav-sim run " + exampleResource("scenarios/doorway.yaml") +
      " --robot udp://127.0.0.1:5600");
  return cmd;
}

namespace {

Result<std::unique_ptr<LinkRobot>> connectRobot(const RunOptions& o) {
  auto address = parseUdpUrl(o.robot);
  if (!address) return address.error();
  return LinkRobot::connectUdp(address->host, address->port, o.robot_id, o.key.string());
}

}  // namespace

int runRunCommand(const RunOptions& o) {
  const auto fail = [](const std::string& message) {
    std::fprintf(stderr, "colav-sim run: %s\n", message.c_str());
    return 2;
  };
  auto setup = loadRunSetup(o.scenario, o.params, o.path_lengths);
  if (!setup) return fail(setup.error().message);
  if (!o.robot.empty()) {
    if (auto address = parseUdpUrl(o.robot); !address) return fail(address.error().message);
  }
  // Every output goes to a temporary file beside its target, put in place only once the drive
  // is done and written whole: a run that fails (a bad path for one output, a drive that cannot
  // start, a full disk) leaves every existing output as it was.
  RunHooks hooks;
  std::optional<OutputFile> trace;
  if (!o.trace.empty()) {
    auto out = OutputFile::open(o.trace, "the trace");
    if (!out) return fail(out.error().message);
    trace = std::move(out.value());
    trace->stream() << traceHeader() << '\n';
    hooks.on_step = [&trace](const SimState& s) { trace->stream() << traceRow(s) << '\n'; };
  }
  if (o.verbose) {
    printCycleHeader();
    hooks.on_cycle = [](const SensorFrame& f, const core::StepResult& r) {
      printCycle(f, r, true);
    };
  }
  std::optional<OutputTarget> record_target;
  std::unique_ptr<Recorder> recorder;
  // The live view serves the recorder's messages: a recorder (with no file unless --record) taps
  // each to the server; those before the server is up (the scenario) wait in `early`.
  const bool live = o.foxglove_port >= 0;
  std::unique_ptr<FoxgloveServer> server;
  struct Early {
    std::uint16_t channel;
    std::uint64_t t;
    std::string data;
  };
  std::vector<Early> early;
  LiveTeleop teleop;
  MessageTap tap;
  if (live) {
    tap = [&server, &early](std::uint16_t channel, std::uint64_t t, const std::string& data) {
      if (server) {
        server->publish(channel, t, data);
      } else {
        early.push_back({channel, t, data});
      }
    };
  }
  if (!o.record.empty()) {
    // A recording is the drive's black box: a new one is written in place, so that a runner
    // killed mid-drive leaves what it recorded (each message flushed) under the name asked for.
    auto target =
        OutputTarget::prepare(o.record, "the recording", OutputTarget::WhenKilled::kWhatWasWritten);
    if (!target) return fail(target.error().message);
    record_target = std::move(target.value());
    std::ifstream text_in(o.scenario);
    const std::string text((std::istreambuf_iterator<char>(text_in)),
                           std::istreambuf_iterator<char>());
    auto r = Recorder::create(record_target->writePath(), setup->scenario.name, text,
                              o.robot.empty() ? "simulator" : o.robot, tap);
    if (!r) return fail(record_target->naming(r.error().message));
    recorder = std::move(r.value());
  } else if (live) {
    std::ifstream text_in(o.scenario);
    const std::string text((std::istreambuf_iterator<char>(text_in)),
                           std::istreambuf_iterator<char>());
    auto r = Recorder::create({}, setup->scenario.name, text,
                              o.robot.empty() ? "simulator" : o.robot, tap);
    if (!r) return fail(r.error().message);
    recorder = std::move(r.value());
  }
  if (recorder) hooks.on_command = [rec = recorder.get()](const CycleRecord& c) { rec->cycle(c); };
  // The wall clock at the drive's time 0: the live view paces the simulator to it and tells
  // its clients (serverInfo metadata stamp_zero_unix_ns), so that they can measure latency.
  const auto live_start = std::chrono::steady_clock::now();
  if (live) {
    std::vector<LiveChannel> channels;
    for (const RecordedChannel& c : recorder->channels()) {
      channels.push_back({c.id, c.topic, c.schema_name, c.schema});
    }
    const auto unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::system_clock::now().time_since_epoch());
    auto s = FoxgloveServer::start(
        o.foxglove_host, static_cast<std::uint16_t>(o.foxglove_port), std::move(channels),
        "colav-sim " + setup->scenario.name, static_cast<std::uint64_t>(unix_ns.count()),
        [&teleop](const std::string& topic, const std::string&, const std::string& text) {
          teleop.take(topic, text);
        });
    if (!s) return fail(s.error().message);
    server = std::move(s.value());
    for (const Early& e : early) server->publish(e.channel, e.t, e.data);
    early.clear();
    if (!o.quiet) {
      std::fprintf(stderr,
                   "colav-sim run: live view on ws://%s:%u (Foxglove WebSocket; no "
                   "authentication)\n",
                   o.foxglove_host.c_str(), static_cast<unsigned>(server->port()));
    }
    if (o.robot.empty()) {  // the simulator in real time, so that a person can watch
      hooks.on_step = [live_start, trace_step = std::move(hooks.on_step)](const SimState& st) {
        if (trace_step) trace_step(st);
        std::this_thread::sleep_until(
            live_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(st.t_s)));
      };
    }
  }
  std::optional<OutputFile> report_file;  // opened before the drive: a bad path fails at once
  if (!o.report.empty()) {
    auto out = OutputFile::open(o.report, "the report");
    if (!out) return fail(out.error().message);
    report_file = std::move(out.value());
  }

  RunReport report;
  if (o.robot.empty() && live) {  // runScenario's loop, with a Teleop panel's Twists
    const auto wall_start = std::chrono::steady_clock::now();
    SimulatedDrive drive(setup->scenario, setup->params, hooks);
    do {  // a Twist drives directly, through Planner::limit as every teleop command
      if (const auto input = teleop.poll(setup->params)) {
        if (drive.mode() != DriveMode::kDirect) drive.setMode(DriveMode::kDirect);
        drive.setTeleop(*input);
      }
    } while (drive.cycle());
    report = drive.report();
    report.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  } else if (o.robot.empty()) {
    report = runScenario(setup->scenario, setup->params, hooks);
  } else {
    auto robot = connectRobot(o);
    if (!robot) return fail(robot.error().message);
    if (o.key.empty()) {
      std::fprintf(stderr,
                   "colav-sim run: warning: the link to %s is not authenticated (give --key): "
                   "whoever can reach it can read the robot's scans and odometry, drive it by "
                   "copying our session, make the robot refuse our commands, and send us false "
                   "scans that steer it into an obstacle\n",
                   o.robot.c_str());
    }
    holdLowerLimits(robot.value()->robotLimits(), setup->scenario.robot, setup->params);
    LinkRobot* link = robot.value().get();
    const auto wall_start = std::chrono::steady_clock::now();
    DriveSession drive(setup->scenario, std::move(robot.value()), setup->params, hooks);
    while (drive.cycle()) {
    }
    report = drive.report();
    report.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    if (!o.quiet) {
      const link::LinkStatus st = link->status();
      std::fprintf(stderr,
                   "colav-sim run: link: rtt %.1f ms (max %.1f), loss %.1f %%, %llu refused, "
                   "%llu refused by the robot, %llu stale scans skipped\n",
                   1e3 * st.rtt_s, 1e3 * st.rtt_max_s, 100.0 * st.loss,
                   static_cast<unsigned long long>(st.counters.refused()),
                   static_cast<unsigned long long>(st.refused_by_robot),
                   static_cast<unsigned long long>(link->staleScans()));
    }
  }
  if (report.outcome == RunOutcome::kError) {
    return fail(o.scenario.string() + ": " + report.message);
  }
  if (recorder) {  // the report ends the recording and goes to the live view
    if (Status st = recorder->close(&report); !st) {
      return fail(record_target ? record_target->naming(st.error().message) : st.error().message);
    }
  }
  if (server) {
    const std::uint64_t sent = server->sent(), queued = server->droppedQueued(),
                        slow = server->droppedSlowClient();
    server.reset();  // the clients told the drive ended
    if (!o.quiet) {
      std::fprintf(stderr,
                   "colav-sim run: live view: %llu messages sent, %llu dropped (queue full), "
                   "%llu dropped (a client too slow)\n",
                   static_cast<unsigned long long>(sent), static_cast<unsigned long long>(queued),
                   static_cast<unsigned long long>(slow));
    }
  }
  if (report_file) report_file->stream() << toJson(report) << '\n';
  // Every output checked to its last byte before any replaces its target: a full disk or a
  // /dev/full for one leaves the others as they were too.
  for (std::optional<OutputFile>* file : {&trace, &report_file}) {
    if (!*file) continue;
    if (Status st = (*file)->finish(); !st) return fail(st.error().message);
  }
  if (trace) {
    if (Status st = trace->commit(); !st) return fail(st.error().message);
  }
  if (record_target) {
    if (Status st = record_target->commit(); !st) return fail(st.error().message);
  }
  if (report_file) {
    if (Status st = report_file->commit(); !st) return fail(st.error().message);
  }
  if (!o.quiet && o.report != "-") std::cout << summaryLine(report) << '\n';
  return report.metExpectation() ? 0 : 1;
}

}  // namespace colav::sim
