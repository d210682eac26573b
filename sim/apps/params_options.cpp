#include "params_options.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <utility>

#include "colav/io/params_file.hpp"

namespace colav::sim {

void addParamOptions(CLI::App& cmd, ParamOptions& o) {
  cmd.add_option("--params", o.file, "Parameter file (YAML) to start from")
      ->check(CLI::ExistingFile);
  cmd.add_option("--set", o.sets, "Override one parameter, name=value (repeatable)");
}

Result<core::Params> resolveParams(const ParamOptions& o, core::Params base) {
  return io::applyParamOverrides(std::move(base), o.file, o.sets);
}

CLI::App* addParamsCommand(CLI::App& app, ParamOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "params", "Print the full parameter file (every parameter with its unit and description)");
  addParamOptions(*cmd, o);
  cmd->footer(
      "Exit status: 0, or 2 for a bad parameter file or --set.\n"
      "Example: colav-sim params --set l_sec=0.1 > my_robot.yaml");
  return cmd;
}

int runParamsCommand(const ParamOptions& o) {
  const auto params = resolveParams(o);
  if (!params) {
    std::fprintf(stderr, "colav-sim params: %s\n", params.error().message.c_str());
    return 2;
  }
  std::fputs(io::dumpParams(params.value()).c_str(), stdout);
  return 0;
}

}  // namespace colav::sim
