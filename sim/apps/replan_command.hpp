#pragma once

#include <filesystem>

#include "params_options.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim replan` was asked to do.
struct ReplanOptions {
  std::filesystem::path log;     ///< our recording (MCAP) or a CARMEN log
  ParamOptions params;           ///< without any: the defaults
  bool recorded_params = false;  ///< re-plan with the parameters as recorded
  std::filesystem::path report;  ///< JSON: the summary and every cycle; "-" for stdout
  std::filesystem::path csv;     ///< one row per cycle
  bool quiet = false;
};

CLI::App* addReplanCommand(CLI::App& app, ReplanOptions& options);
/// 0 when it re-planned every cycle without bad input, 1 when some cycle was bad input, 2 for a
/// bad file or option.
int runReplanCommand(const ReplanOptions& options);

}  // namespace colav::sim
