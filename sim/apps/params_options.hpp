#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "colav/core/params.hpp"
#include "colav/core/result.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// The parameter options every subcommand that runs the planner shares.
struct ParamOptions {
  std::filesystem::path file;     ///< optional parameter file (YAML)
  std::vector<std::string> sets;  ///< name=value overrides, applied after the file
};

/// Adds --params FILE and --set name=value to `cmd`.
void addParamOptions(CLI::App& cmd, ParamOptions& options);

/// `base` (the defaults, or a scenario's parameters), then the file, then each --set in order;
/// the first problem is the error.
[[nodiscard]] Result<core::Params> resolveParams(const ParamOptions& options,
                                                 core::Params base = {});

/// What `colav-sim params` was asked to do.
struct ParamsCommandOptions {
  ParamOptions params;
  bool reference = false;        ///< the Markdown parameter reference instead of a file
  std::filesystem::path output;  ///< empty or "-": stdout
};

/// Adds the `params` subcommand: prints the full parameter file that the options give, or
/// with --reference the parameter reference (Markdown, resources/guide/parameters.md).
CLI::App* addParamsCommand(CLI::App& app, ParamsCommandOptions& options);
/// Runs it: 0, or 2 with the problem on stderr.
int runParamsCommand(const ParamsCommandOptions& options);

}  // namespace colav::sim
