#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "colav/core/result.hpp"

namespace colav::gui {

class MainWindow;

/// One command of the studio's scripts.
struct ScriptCommandInfo {
  std::string_view name;
  std::string_view usage;  ///< the whole command with its arguments, as --help and errors show it
  std::string_view what;   ///< what it does, one line
};

/// Every command runScript knows, in the order --help lists them: the reader dispatches from
/// this same table, so the help and the errors cannot miss one.
[[nodiscard]] std::span<const ScriptCommandInfo> scriptCommands();

/// Runs a studio script: one command a line (see scriptCommands()), `#` starts a comment.
/// The first bad line stops the script; the error names the file, the line and what was expected.
Status runScript(MainWindow& window, const std::filesystem::path& script);

}  // namespace colav::gui
