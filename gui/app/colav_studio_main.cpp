// colav-studio: the desktop tool to tune the planner and drive a robot; with
// QT_QPA_PLATFORM=offscreen and --quit it runs scripted, without a display.
#include <CLI/CLI.hpp>
#include <QApplication>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <tuple>
#include <vector>

#include "cli_checks.hpp"
#include "colav/core/version.hpp"
#include "colav/sim/output_file.hpp"
#include "colav/sim/resources.hpp"
#include "main_window.hpp"
#include "script.hpp"

namespace {

/// Qt's offscreen platform says on every window that it cannot propagate size hints: noise in
/// a scripted run. Everything else goes through as Qt would print it.
void quietOffscreen(QtMsgType type, const QMessageLogContext& context, const QString& message) {
  if (message.contains(QLatin1String("propagateSizeHints"))) return;
  const QByteArray text = qFormatLogMessage(type, context, message).toLocal8Bit();
  std::fprintf(stderr, "%s\n", text.constData());
}

/// The script commands for --help, from the table the script reader runs.
std::string scriptHelp() {
  std::string out = "Script commands (--script), one a line; # starts a comment:\n";
  for (const colav::gui::ScriptCommandInfo& c : colav::gui::scriptCommands()) {
    out += "  " + std::string(c.usage) + "\n      " + std::string(c.what) + "\n";
  }
  return out + "\n";
}

/// Whether the command line asks only for --help or --version: answered without a display.
bool onlyAsks(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    for (const char* flag : {"--help", "-h", "--version"}) {
      if (std::strcmp(argv[i], flag) == 0) return true;
    }
  }
  return false;
}

/// Why Qt would find no screen to open the window on (empty: there is one, or another platform
/// was chosen), so the program can say so instead of aborting.
std::string noDisplay(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-platform") == 0) return {};
  }
  const char* platform = std::getenv("QT_QPA_PLATFORM");
  if (platform != nullptr && *platform != '\0' && std::strncmp(platform, "xcb", 3) != 0) return {};
  const char* x = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((x != nullptr && *x != '\0') || (wayland != nullptr && *wayland != '\0')) return {};
  return "no display to open the window on (neither DISPLAY nor WAYLAND_DISPLAY is set); for a "
         "scripted run without one, set QT_QPA_PLATFORM=offscreen and pass --quit";
}

}  // namespace

int main(int argc, char** argv) {
  qInstallMessageHandler(quietOffscreen);
  // --help and --version need no display; everything else needs Qt's application.
  std::optional<QApplication> qt_app;
  if (!onlyAsks(argc, argv)) {
    if (const std::string why = noDisplay(argc, argv); !why.empty()) {
      std::fprintf(stderr, "colav-studio: %s\n", why.c_str());
      return 2;
    }
    qt_app.emplace(argc, argv);  // takes Qt's own options (-platform, ...) out of argv
  }
  QApplication::setApplicationName("colav-studio");
  QApplication::setOrganizationName("colav");
  // The desktop entry (packaging/) it belongs to, so a desktop shows its icon and name.
  QGuiApplication::setDesktopFileName("io.github.colav.Studio");
  QApplication::setApplicationVersion(colav::kVersion);

  CLI::App cli{"colav-studio: tune the colav planner on simulated scenarios and drive robots"};
  cli.set_version_flag("--version", std::string("colav-studio ") + colav::kVersion);
  colav::gui::OpenRequest request;
  std::filesystem::path script, screenshot, report;
  double run_for = 0.0;
  bool quit = false;
  cli.add_option("--scenario", request.scenario, "Scenario file (default: office.yaml)")
      ->check(CLI::ExistingFile);
  cli.add_option("--params", request.params_file, "Parameter file (YAML) over the scenario's")
      ->check(CLI::ExistingFile);
  cli.add_option("--set", request.sets, "Override one parameter, name=value (repeatable)");
  cli.add_option("--script", script, "Run a script of studio commands (listed below)")
      ->check(CLI::ExistingFile);
  cli.add_option("--run-for", run_for, "Simulated seconds to run after the script")
      ->check(colav::sim::finiteIn(0.0, 3600.0, "seconds"));
  cli.add_option("--screenshot", screenshot, "Save the window as PNG at the end");
  cli.add_option("--report", report, "Write the run report (JSON) at the end");
  cli.add_flag("--quit", quit, "Quit when done instead of staying open");
  std::filesystem::path record_dir;
  bool no_record = false;
  double record_cap_gb = colav::gui::SimController::kDefaultRecordingCap / 1e9;
  cli.add_option("--record-dir", record_dir,
                 "Record every drive here (default: $COLAV_RECORD_DIR, the source tree's logs/, or "
                 "~/.local/share/colav/recordings when installed)");
  cli.add_flag("--no-record", no_record, "Record nothing");
  cli.add_option("--record-cap", record_cap_gb,
                 "Keep the recordings folder within this many GB (the oldest go first)")
      ->check(colav::sim::finiteIn(0.001, 10000.0, "GB"))
      ->capture_default_str();
  std::string robot_url;
  colav::gui::RobotAddress robot;
  cli.add_option("--robot", robot_url,
                 "Drive the robot at udp://HOST:PORT (colav-robot, or a real one) instead of the "
                 "simulator")
      ->check(colav::sim::udpAddress());
  cli.add_option("--key", robot.key_file, "The link's pre-shared key file")
      ->check(CLI::ExistingFile);
  cli.add_option("--robot-id", robot.robot_id, "The robot's id on the link")
      ->check(colav::sim::wholeIn(0, colav::sim::kMaxRobotId))
      ->capture_default_str();
  std::filesystem::path tune;
  cli.add_option("--tune", tune,
                 "Open the output folder of colav-sim tune --out: its best parameters (best.yaml) "
                 "over the scenario's, and the plot of its evaluations")
      ->check(CLI::ExistingDirectory);
  int foxglove_port = -1;
  cli.add_option("--foxglove", foxglove_port,
                 "Serve the drive live on 127.0.0.1:PORT (0: any free one) over the Foxglove "
                 "WebSocket protocol (Foxglove's and Lichtblick's \"Foxglove WebSocket\" "
                 "connection), as the Live view panel's toggle does; a Twist on /cmd_vel drives, "
                 "capped by the planner's braking checks. The protocol has NO authentication")
      ->check(colav::sim::wholeIn(0, 65535));
  const std::string doorway = colav::sim::resourceFile("scenarios/doorway.yaml").string();
  cli.footer(
      std::string("Without a display: QT_QPA_PLATFORM=offscreen colav-studio --scenario F.yaml "
                  "--run-for 10 --screenshot out.png --report r.json --quit\n\n") +
      scriptHelp() +
      "The space bar is the emergency stop, anywhere in the window. Qt's own options (-platform "
      "offscreen, ...) are taken too.\n\n"
      "Exit status: 0 done (the window closed, or the work finished with --quit), 2 bad input "
      "(the command line, the scenario, the parameters, a script line, a robot it cannot reach, "
      "a screenshot or report it cannot write).\n"
      "\nExamples:\n"
      "  colav-studio\n"
      "  colav-studio --scenario " + doorway + " --set l_sec=0.1\n"
      "  QT_QPA_PLATFORM=offscreen colav-studio --scenario " + doorway +
      " --run-for 10 --screenshot doorway.png --report r.json --quit\n"
      "  colav-studio --robot udp://127.0.0.1:5600 --key robot.key\n"
      "  colav-studio --scenario " + doorway + " --tune tune-out/\n"
      "  colav-studio --foxglove 8765");
  colav::sim::checkEveryOption(cli);  // last: NaN, infinity and empty values refused everywhere
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (request.scenario.empty()) request.scenario = colav::sim::defaultScenario();

  // A scripted run (--quit) starts from the scenario and the command line alone.
  colav::gui::MainWindow window(nullptr, !quit);
  if (no_record) {
    window.setRecording({});
  } else {
    const std::filesystem::path folder =
        record_dir.empty() ? colav::sim::defaultRecordingFolder() : record_dir;
    // A file there would record nothing and say nothing; a folder not there yet is made.
    std::error_code ec;
    if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec)) {
      std::fprintf(stderr, "colav-studio: the recordings folder %s is not a folder\n",
                   folder.c_str());
      return 2;
    }
    window.setRecording(folder, static_cast<std::uintmax_t>(record_cap_gb * 1e9));
  }
  // The outputs the command line asks for, prepared beside their targets before any work and
  // put in place together at the end: a run that fails (a script line, a report it cannot
  // write) leaves an earlier screenshot and report as they were.
  std::optional<colav::sim::OutputTarget> screenshot_target, report_target;
  for (auto [path, what, target] :
       {std::tuple{&screenshot, "the screenshot", &screenshot_target},
        std::tuple{&report, "the report", &report_target}}) {
    if (path->empty()) continue;
    auto prepared = colav::sim::OutputTarget::prepare(*path, what);
    if (!prepared) {
      std::fprintf(stderr, "colav-studio: %s\n", prepared.error().message.c_str());
      return 2;
    }
    *target = std::move(prepared.value());
  }
  if (colav::Status st = window.open(request); !st) {
    std::fprintf(stderr, "colav-studio: %s\n", st.error().message.c_str());
    return 2;
  }
  window.show();
  window.sync();
  if (!robot_url.empty()) {
    auto url = colav::sim::parseUdpUrl(robot_url);
    if (!url) {
      std::fprintf(stderr, "colav-studio: %s\n", url.error().message.c_str());
      return 2;
    }
    robot.host = url->host;
    robot.port = url->port;
    if (colav::Status st = window.connectRobot(robot); !st) {
      std::fprintf(stderr, "colav-studio: %s\n", st.error().message.c_str());
      return 2;
    }
    if (robot.key_file.empty()) {
      std::fprintf(stderr, "colav-studio: warning: the link to %s is not authenticated: anyone on "
                   "the network can drive the robot (give --key)\n", robot_url.c_str());
    }
  }
  if (!tune.empty()) {
    if (colav::Status st = window.openTune(tune); !st) {
      std::fprintf(stderr, "colav-studio: %s\n", st.error().message.c_str());
      return 2;
    }
  }
  if (foxglove_port >= 0) {
    if (colav::Status st = window.startLive(foxglove_port); !st) {
      std::fprintf(stderr, "colav-studio: %s\n", st.error().message.c_str());
      return 2;
    }
    std::fprintf(stderr,
                 "colav-studio: live view on ws://127.0.0.1:%d (Foxglove WebSocket; no "
                 "authentication)\n",
                 window.livePort());
  }
  if (!script.empty()) {
    if (colav::Status st = colav::gui::runScript(window, script); !st) {
      std::fprintf(stderr, "colav-studio: %s\n", st.error().message.c_str());
      return 2;
    }
  }
  if (run_for > 0.0) window.runFor(run_for);
  if (screenshot_target) {
    if (colav::Status st = window.screenshot(screenshot_target->writePath()); !st) {
      std::fprintf(stderr, "colav-studio: %s\n",
                   screenshot_target->naming(st.error().message).c_str());
      return 2;
    }
  }
  if (report_target) {
    if (colav::Status st = window.writeReport(report_target->writePath()); !st) {
      std::fprintf(stderr, "colav-studio: %s\n", report_target->naming(st.error().message).c_str());
      return 2;
    }
  }
  for (std::optional<colav::sim::OutputTarget>* target : {&screenshot_target, &report_target}) {
    if (!*target) continue;
    if (colav::Status st = (*target)->commit(); !st) {
      std::fprintf(stderr, "colav-studio: %s\n", st.error().message.c_str());
      return 2;
    }
  }
  if (quit) return 0;
  return QApplication::exec();
}
