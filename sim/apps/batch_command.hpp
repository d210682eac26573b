#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "params_options.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim batch` was asked to do.
struct BatchOptions {
  std::vector<std::filesystem::path> scenarios;
  int jobs = 0;             ///< 0: one per core
  std::string shard;        ///< "I/N": run only this machine's share
  ParamOptions params;      ///< each --set may list several values to sweep
  std::filesystem::path report;  ///< JSON Lines, one line per run as it finishes
  std::filesystem::path path_lengths;
  bool quiet = false;
  bool no_progress = false;
};

/// Adds the `batch` subcommand: many scenarios (and parameter sweeps) in parallel.
CLI::App* addBatchCommand(CLI::App& app, BatchOptions& options);

/// 0 when every run met its expectation, 1 when one did not, 2 for bad input.
int runBatchCommand(const BatchOptions& options);

}  // namespace colav::sim
