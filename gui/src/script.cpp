#include "script.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "main_window.hpp"

namespace colav::gui {
namespace {

bool number(const std::string& text, double& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc{} && ptr == end && std::isfinite(out);
}

}  // namespace

Status runScript(MainWindow& window, const std::filesystem::path& script) {
  std::ifstream in(script);
  if (!in) return Error{script.string() + ": cannot open the script"};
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
    const std::string& cmd = w[0];
    const auto wrong = [&](const std::string& usage) {
      return Error{where + "expected '" + usage + "', got '" + line + "'"};
    };
    if (cmd == "set") {
      if (w.size() != 3) return wrong("set NAME VALUE");
      if (Status st = window.setParam(w[1], w[2]); !st) return Error{where + st.error().message};
    } else if (cmd == "goal") {
      double x = 0, y = 0, yaw = 0;
      if ((w.size() != 3 && w.size() != 4) || !number(w[1], x) || !number(w[2], y) ||
          (w.size() == 4 && !number(w[3], yaw))) {
        return wrong("goal X Y [YAW]");
      }
      window.setGoal(x, y, w.size() == 4 ? std::optional<double>(yaw) : std::nullopt);
      window.sync();
    } else if (cmd == "run") {
      double s = 0;
      if (w.size() != 2 || !number(w[1], s) || s < 0 || s > 3600) return wrong("run SECONDS (0 to 3600)");
      window.runFor(s);
    } else if (cmd == "reset") {
      if (w.size() != 1) return wrong("reset");
      window.resetDrive();
    } else if (cmd == "mode") {
      static const std::map<std::string, sim::DriveMode> kModes = {
          {"autonomous", sim::DriveMode::kAutonomous},
          {"assisted", sim::DriveMode::kAssisted},
          {"direct", sim::DriveMode::kDirect}};
      if (w.size() != 2 || kModes.count(w[1]) == 0) return wrong("mode autonomous|assisted|direct");
      window.setMode(kModes.at(w[1]));
      window.sync();
    } else if (cmd == "press" || cmd == "release") {
      static const std::map<std::string, int> kKeys = {
          {"up", Qt::Key_Up},   {"down", Qt::Key_Down}, {"left", Qt::Key_Left},
          {"right", Qt::Key_Right}, {"w", Qt::Key_W}, {"a", Qt::Key_A},
          {"s", Qt::Key_S},     {"d", Qt::Key_D}};
      if (w.size() != 2 || kKeys.count(w[1]) == 0) {
        return wrong(cmd + " up|down|left|right|w|a|s|d");
      }
      window.driveKey(kKeys.at(w[1]), cmd == "press");
      window.sync();
    } else if (cmd == "view") {
      double x = 0, y = 0, scale = 0;
      if (w.size() != 4 || !number(w[1], x) || !number(w[2], y) || !number(w[3], scale) ||
          scale <= 0) {
        return wrong("view X Y PIXELS_PER_METRE");
      }
      window.mapView()->setView({x, y}, scale);
    } else if (cmd == "screenshot") {
      if (w.size() != 2) return wrong("screenshot FILE.png");
      if (Status st = window.screenshot(w[1]); !st) return Error{where + st.error().message};
    } else if (cmd == "export") {
      double width = 0, height = 0;
      const auto pixels = [](double v) { return v >= 16 && v <= 4000 && v == std::floor(v); };
      if ((w.size() != 2 && w.size() != 4) ||
          (w.size() == 4 && (!number(w[2], width) || !number(w[3], height) || !pixels(width) ||
                             !pixels(height)))) {
        return wrong("export FILE.png|FILE.svg [WIDTH HEIGHT] (16 to 4000 pixels)");
      }
      std::optional<QSize> size;
      if (w.size() == 4) size = QSize(static_cast<int>(width), static_cast<int>(height));
      if (Status st = window.exportMap(w[1], size); !st) return Error{where + st.error().message};
    } else if (cmd == "layer") {
      // The View menu's layers, by a short name each.
      static const std::map<std::string, Layer> kLayers = {
          {"world", Layer::kWorld},       {"grid", Layer::kGrid},
          {"ellipses", Layer::kEllipses}, {"laser", Layer::kLaser},
          {"raw_path", Layer::kRawPath},  {"smooth_path", Layer::kSmoothPath},
          {"triangle", Layer::kTriangle}, {"target", Layer::kTarget},
          {"robot", Layer::kRobot},       {"trail", Layer::kTrail},
          {"goal", Layer::kGoal},         {"legend", Layer::kLegend},
          {"recorded", Layer::kRecorded}};
      if (w.size() != 3 || kLayers.count(w[1]) == 0 || (w[2] != "on" && w[2] != "off")) {
        return wrong("layer world|grid|ellipses|laser|raw_path|smooth_path|triangle|target|robot|"
                     "trail|goal|legend|recorded on|off");
      }
      window.setLayerVisible(kLayers.at(w[1]), w[2] == "on");
    } else if (cmd == "connect") {
      if (w.size() < 2 || w.size() > 4) return wrong("connect udp://HOST:PORT [KEY_FILE] [ROBOT_ID]");
      auto url = sim::parseUdpUrl(w[1]);
      if (!url) return Error{where + url.error().message};
      RobotAddress a;
      a.host = url->host;
      a.port = url->port;
      if (w.size() >= 3 && w[2] != "-") a.key_file = w[2];
      double id = 1;
      if (w.size() == 4 && (!number(w[3], id) || id < 0 || id != std::floor(id))) {
        return wrong("connect udp://HOST:PORT [KEY_FILE] [ROBOT_ID]");
      }
      a.robot_id = static_cast<std::uint32_t>(id);
      if (Status st = window.connectRobot(a); !st) return Error{where + st.error().message};
    } else if (cmd == "replay") {
      if (w.size() != 2) return wrong("replay FILE.mcap|CARMEN.log");
      if (Status st = window.openRecording(w[1]); !st) return Error{where + st.error().message};
    } else if (cmd == "seek") {
      double k = 0;
      if (w.size() != 2 || !number(w[1], k) || k < 0 || k != std::floor(k)) return wrong("seek CYCLE");
      window.seek(static_cast<int>(k));
    } else if (cmd == "disconnect") {
      if (w.size() != 1) return wrong("disconnect");
      window.disconnectRobot();
    } else if (cmd == "estop") {
      if (w.size() != 2 || (w[1] != "on" && w[1] != "off")) return wrong("estop on|off");
      if (w[1] == "on") window.emergencyStop();
      else window.releaseEmergency();
      window.sync();
    } else if (cmd == "report") {
      if (w.size() != 2) return wrong("report FILE.json");
      if (Status st = window.writeReport(w[1]); !st) return Error{where + st.error().message};
    } else {
      return Error{where + "unknown command '" + cmd +
                   "' (expected set, goal, run, reset, mode, press, release, view, layer, screenshot, export, "
                   "report, connect, disconnect, estop, replay or seek)"};
    }
  }
  return {};
}

}  // namespace colav::gui
