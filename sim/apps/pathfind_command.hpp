#pragma once

#include <filesystem>
#include <iosfwd>
#include <vector>

#include "colav/core/params.hpp"
#include "colav/core/result.hpp"
#include "colav/io/movingai.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim pathfind` was asked to do.
struct PathfindOptions {
  std::filesystem::path map;
  std::filesystem::path scen;
  core::Heuristic heuristic = core::Heuristic::kOctile;
};

/// The outcome of running GridAStar on every problem of a scenario.
struct PathfindSummary {
  int problems = 0;
  int mismatches = 0;          ///< problems whose cost is off by more than kPathfindTolerance
  double max_abs_error = 0.0;  ///< largest |cost - optimal| over the problems that were solved
  double median_us = 0.0;      ///< median wall time of one search, microseconds
};

/// A cost within this of the stated optimal length counts as a match.
inline constexpr double kPathfindTolerance = 1e-4;

/// Adds the `pathfind` subcommand to `app`, filling `options` when it is parsed.
CLI::App* addPathfindCommand(CLI::App& app, PathfindOptions& options);

/// Runs GridAStar on every problem; mismatches are described on `diagnostics`. An error when a
/// problem does not fit the map (its stated size differs, or its start or goal is blocked).
[[nodiscard]] Result<PathfindSummary> runPathfind(const io::MovingAiMap& map,
                                                  const std::filesystem::path& map_path,
                                                  const std::vector<io::MovingAiProblem>& problems,
                                                  const std::filesystem::path& scen_path,
                                                  core::Heuristic heuristic,
                                                  std::ostream& diagnostics);

/// The subcommand: prints one JSON line to stdout; returns the exit code (0 all match,
/// 1 some mismatch, 2 bad input).
int runPathfindCommand(const PathfindOptions& options);

}  // namespace colav::sim
