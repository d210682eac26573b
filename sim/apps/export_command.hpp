#pragma once

#include <filesystem>

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim export` was asked to do.
struct ExportOptions {
  std::filesystem::path log;  ///< our recording (MCAP) or a CARMEN log
  std::filesystem::path csv;  ///< one row per cycle; "-" for stdout
};

CLI::App* addExportCommand(CLI::App& app, ExportOptions& options);
/// 0, or 2 for a bad file (a cut-short recording exports its whole cycles, with a warning).
int runExportCommand(const ExportOptions& options);

}  // namespace colav::sim
