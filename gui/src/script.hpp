#pragma once

#include <filesystem>
#include <string>

#include "colav/core/result.hpp"

namespace colav::gui {

class MainWindow;

/// Runs a studio script: one command a line, `#` starts a comment.
///   set NAME VALUE        a planner parameter
///   goal X Y [YAW]        a new goal (metres, radians)
///   mode MODE             autonomous, assisted or direct
///   press KEY / release KEY   a drive key: up, down, left, right, w, a, s, d
///   run SECONDS           simulated time, as fast as possible
///   view X Y SCALE        centre the map on (X, Y) at SCALE pixels a metre
///   screenshot FILE.png   the window
///   export FILE.svg|.png  the map view alone
///   report FILE.json      the run report so far
/// The first bad line stops the script; the error names the file and the line.
Status runScript(MainWindow& window, const std::filesystem::path& script);

}  // namespace colav::gui
