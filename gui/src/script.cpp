#include "script.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "colav/io/read_file.hpp"
#include "main_window.hpp"

namespace colav::gui {
namespace {

bool number(const std::string& text, double& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc{} && ptr == end && std::isfinite(out);
}

/// A script line being run: its words, and how to say it was wrong.
struct Call {
  MainWindow& window;
  const std::vector<std::string>& w;
  const std::string& where;
  const std::string& line;
  std::string_view usage;
  [[nodiscard]] Error wrong() const {
    return Error{where + "expected '" + std::string(usage) + "', got '" + line + "'"};
  }
  [[nodiscard]] Status failed(const Status& st) const {
    return st ? st : Status{Error{where + st.error().message}};
  }
};

struct ScriptCommand {
  ScriptCommandInfo info;
  Status (*run)(const Call&);
};

Status setCommand(const Call& c) {
  if (c.w.size() != 3) return c.wrong();
  return c.failed(c.window.setParam(c.w[1], c.w[2]));
}

Status goalCommand(const Call& c) {
  const auto& w = c.w;
  double x = 0, y = 0, yaw = 0;
  if ((w.size() != 3 && w.size() != 4) || !number(w[1], x) || !number(w[2], y) ||
      (w.size() == 4 && !number(w[3], yaw))) {
    return c.wrong();
  }
  c.window.setGoal(x, y, w.size() == 4 ? std::optional<double>(yaw) : std::nullopt);
  c.window.sync();
  return {};
}

Status runCommand(const Call& c) {
  double s = 0;
  if (c.w.size() != 2 || !number(c.w[1], s) || s < 0 || s > 3600) return c.wrong();
  c.window.runFor(s);
  return {};
}

Status resetCommand(const Call& c) {
  if (c.w.size() != 1) return c.wrong();
  c.window.resetDrive();
  return {};
}

Status modeCommand(const Call& c) {
  static const std::map<std::string, sim::DriveMode> kModes = {
      {"autonomous", sim::DriveMode::kAutonomous},
      {"assisted", sim::DriveMode::kAssisted},
      {"direct", sim::DriveMode::kDirect}};
  if (c.w.size() != 2 || kModes.count(c.w[1]) == 0) return c.wrong();
  c.window.setMode(kModes.at(c.w[1]));
  c.window.sync();
  return {};
}

Status keyCommand(const Call& c) {
  static const std::map<std::string, int> kKeys = {
      {"up", Qt::Key_Up},       {"down", Qt::Key_Down}, {"left", Qt::Key_Left},
      {"right", Qt::Key_Right}, {"w", Qt::Key_W},       {"a", Qt::Key_A},
      {"s", Qt::Key_S},         {"d", Qt::Key_D}};
  if (c.w.size() != 2 || kKeys.count(c.w[1]) == 0) return c.wrong();
  c.window.driveKey(kKeys.at(c.w[1]), c.w[0] == "press");
  c.window.sync();
  return {};
}

Status viewCommand(const Call& c) {
  const auto& w = c.w;
  double x = 0, y = 0, scale = 0;
  if (w.size() != 4 || !number(w[1], x) || !number(w[2], y) || !number(w[3], scale) ||
      scale <= 0) {
    return c.wrong();
  }
  c.window.mapView()->setView({x, y}, scale);
  return {};
}

Status layerCommand(const Call& c) {
  // The View menu's layers, by the short name each has.
  const auto& w = c.w;
  if (w.size() != 3 || (w[2] != "on" && w[2] != "off")) return c.wrong();
  const auto& infos = layerInfos();
  const auto info = std::find_if(infos.begin(), infos.end(),
                                 [&](const LayerInfo& i) { return w[1] == i.key; });
  if (info == infos.end()) return c.wrong();
  c.window.setLayerVisible(info->layer, w[2] == "on");
  return {};
}

Status screenshotCommand(const Call& c) {
  if (c.w.size() != 2) return c.wrong();
  return c.failed(c.window.screenshot(c.w[1]));
}

Status exportCommand(const Call& c) {
  const auto& w = c.w;
  double width = 0, height = 0;
  const auto pixels = [](double v) { return v >= 16 && v <= 4000 && v == std::floor(v); };
  if ((w.size() != 2 && w.size() != 4) ||
      (w.size() == 4 &&
       (!number(w[2], width) || !number(w[3], height) || !pixels(width) || !pixels(height)))) {
    return c.wrong();
  }
  std::optional<QSize> size;
  if (w.size() == 4) size = QSize(static_cast<int>(width), static_cast<int>(height));
  return c.failed(c.window.exportMap(w[1], size));
}

Status reportCommand(const Call& c) {
  if (c.w.size() != 2) return c.wrong();
  return c.failed(c.window.writeReport(c.w[1]));
}

Status connectCommand(const Call& c) {
  const auto& w = c.w;
  if (w.size() < 2 || w.size() > 4) return c.wrong();
  auto url = sim::parseUdpUrl(w[1]);
  if (!url) return Error{c.where + url.error().message};
  RobotAddress a;
  a.host = url->host;
  a.port = url->port;
  if (w.size() >= 3 && w[2] != "-") a.key_file = w[2];
  double id = 1;
  if (w.size() == 4 && (!number(w[3], id) || id < 0 || id != std::floor(id))) return c.wrong();
  a.robot_id = static_cast<std::uint32_t>(id);
  return c.failed(c.window.connectRobot(a));
}

Status disconnectCommand(const Call& c) {
  if (c.w.size() != 1) return c.wrong();
  c.window.disconnectRobot();
  return {};
}

Status estopCommand(const Call& c) {
  if (c.w.size() != 2 || (c.w[1] != "on" && c.w[1] != "off")) return c.wrong();
  if (c.w[1] == "on") {
    c.window.emergencyStop();
  } else {
    c.window.releaseEmergency();
  }
  c.window.sync();
  return {};
}

Status replayCommand(const Call& c) {
  if (c.w.size() != 2) return c.wrong();
  return c.failed(c.window.openRecording(c.w[1]));
}

Status seekCommand(const Call& c) {
  double k = 0;
  if (c.w.size() != 2 || !number(c.w[1], k) || k < 0 || k != std::floor(k)) return c.wrong();
  c.window.seek(static_cast<int>(k));
  return {};
}

Status tuneCommand(const Call& c) {
  if (c.w.size() != 2) return c.wrong();
  return c.failed(c.window.openTune(c.w[1]));
}

Status liveCommand(const Call& c) {
  double port = 0;
  if (c.w.size() != 2) return c.wrong();
  if (c.w[1] == "off") {
    c.window.stopLive();
    return {};
  }
  if (!number(c.w[1], port) || port < 0 || port > 65535 || port != std::floor(port))
    return c.wrong();
  if (Status st = c.window.startLive(static_cast<int>(port)); !st) return c.failed(st);
  // The address, for whoever started the script (port 0: the one chosen).
  std::fprintf(
      stderr,
      "colav-studio: live view on ws://127.0.0.1:%d (Foxglove WebSocket; no authentication)\n",
      c.window.livePort());
  return {};
}

Status playCommand(const Call& c) {
  if (c.w.size() != 1) return c.wrong();
  c.window.play();
  return {};
}

constexpr std::array kCommands{
    ScriptCommand{{"set", "set NAME VALUE", "set a planner parameter"}, setCommand},
    ScriptCommand{{"goal", "goal X Y [YAW]", "a new goal (metres, radians)"}, goalCommand},
    ScriptCommand{
        {"run", "run SECONDS", "drive this much simulated time (0 to 3600), as fast as possible"},
        runCommand},
    ScriptCommand{{"reset", "reset", "the drive again from t = 0"}, resetCommand},
    ScriptCommand{{"mode", "mode autonomous|assisted|direct", "who steers"}, modeCommand},
    ScriptCommand{{"press", "press up|down|left|right|w|a|s|d", "hold a drive key"}, keyCommand},
    ScriptCommand{{"release", "release up|down|left|right|w|a|s|d", "let a drive key go"},
                  keyCommand},
    ScriptCommand{{"view", "view X Y PIXELS_PER_METRE", "centre the map on (X, Y) at this scale"},
                  viewCommand},
    ScriptCommand{{"layer",
                   "layer world|grid|ellipses|laser|raw_path|smooth_path|triangle|target|robot|"
                   "trail|goal|legend|recorded on|off",
                   "show or hide a layer of the map"},
                  layerCommand},
    ScriptCommand{{"screenshot", "screenshot FILE.png", "save the window"}, screenshotCommand},
    ScriptCommand{{"export", "export FILE.png|FILE.svg [WIDTH HEIGHT]",
                   "save the map alone, or a crop of 16 to 4000 pixels about its centre"},
                  exportCommand},
    ScriptCommand{{"report", "report FILE.json", "write the run report so far"}, reportCommand},
    ScriptCommand{
        {"connect", "connect udp://HOST:PORT [KEY_FILE|-] [ROBOT_ID]", "drive a robot over UDP"},
        connectCommand},
    ScriptCommand{{"disconnect", "disconnect", "back to the simulator"}, disconnectCommand},
    ScriptCommand{{"estop", "estop on|off", "latch or release the emergency stop"}, estopCommand},
    ScriptCommand{
        {"replay", "replay FILE.mcap|CARMEN.log", "replay a recording with the current parameters"},
        replayCommand},
    ScriptCommand{{"seek", "seek CYCLE", "go to a cycle of the replay"}, seekCommand},
    ScriptCommand{{"tune", "tune FOLDER",
                   "open a tune's output (colav-sim tune --out): its best parameters, its plot"},
                  tuneCommand},
    ScriptCommand{
        {"live", "live PORT|off",
         "serve the drive live over the Foxglove WebSocket protocol on 127.0.0.1:PORT (0: any "
         "free one; no authentication), or stop"},
        liveCommand},
    ScriptCommand{{"play", "play", "play the drive in real time (it goes on after the script)"},
                  playCommand},
};

std::string commandNames() {
  std::string out;
  for (size_t i = 0; i < kCommands.size(); ++i) {
    if (i > 0) out += i + 1 == kCommands.size() ? " or " : ", ";
    out += kCommands[i].info.name;
  }
  return out;
}

}  // namespace

std::span<const ScriptCommandInfo> scriptCommands() {
  static const auto infos = [] {
    std::array<ScriptCommandInfo, kCommands.size()> out{};
    for (size_t i = 0; i < kCommands.size(); ++i) out[i] = kCommands[i].info;
    return out;
  }();
  return infos;
}

Status runScript(MainWindow& window, const std::filesystem::path& script) {
  // A regular file only, of at most 1 MiB: a pipe or /dev/zero as the script is refused.
  Result<std::string> text = io::readRegularFile(script, "studio script", io::kMaxParamsBytes);
  if (!text) return text.error();
  std::istringstream in(text.value());
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string where = script.string() + ":" + std::to_string(n) + ": ";
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.empty()) continue;
    const auto command = std::find_if(kCommands.begin(), kCommands.end(),
                                      [&](const ScriptCommand& c) { return c.info.name == w[0]; });
    if (command == kCommands.end()) {
      return Error{where + "unknown command '" + w[0] + "' (expected " + commandNames() + ")"};
    }
    if (Status st = command->run(Call{window, w, where, line, command->info.usage}); !st) return st;
  }
  return {};
}

}  // namespace colav::gui
