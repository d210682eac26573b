#include "params_options.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <utility>

#include "colav/io/param_reference.hpp"
#include "colav/io/params_file.hpp"
#include "colav/sim/output_file.hpp"

namespace colav::sim {

void addParamOptions(CLI::App& cmd, ParamOptions& o) {
  cmd.add_option("--params", o.file, "Parameter file (YAML) to start from")
      ->check(CLI::ExistingFile);
  cmd.add_option(
      "--set", o.sets,
      "Override one parameter, name=value (repeatable; colav-sim params --reference lists "
      "them)");
}

Result<core::Params> resolveParams(const ParamOptions& o, core::Params base) {
  return io::applyParamOverrides(std::move(base), o.file, o.sets);
}

CLI::App* addParamsCommand(CLI::App& app, ParamsCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "params", "Print the full parameter file (every parameter with its unit and description)");
  addParamOptions(*cmd, o.params);
  CLI::Option* reference = cmd->add_flag(
      "--reference", o.reference,
      "Print the parameter reference instead: Markdown tables of every parameter's default, "
      "range, unit and description (resources/guide/parameters.md)");
  reference->excludes(cmd->get_option("--params"))->excludes(cmd->get_option("--set"));
  cmd->add_option("-o,--output", o.output, "Write to this file instead of stdout (- for stdout)");
  cmd->footer(
      "The file lists every parameter with its value, unit, range and description as comments; "
      "loading it gives exactly these parameters back.\n"
      "Exit status: 0, or 2 for a bad parameter file or --set, or an output file it cannot "
      "write.\n"
      "Examples:\n"
      "  colav-sim params --set l_sec=0.1 > my_robot.yaml\n"
      "  colav-sim params --reference -o parameters.md");
  return cmd;
}

int runParamsCommand(const ParamsCommandOptions& o) {
  std::string text;
  if (o.reference) {
    text = io::paramReferenceMarkdown();
  } else {
    const auto params = resolveParams(o.params);
    if (!params) {
      std::fprintf(stderr, "colav-sim params: %s\n", params.error().message.c_str());
      return 2;
    }
    text = io::dumpParams(params.value());
  }
  if (Status st = writeOutput(o.output.empty() ? "-" : o.output, text, "the output"); !st) {
    std::fprintf(stderr, "colav-sim params: %s\n", st.error().message.c_str());
    return 2;
  }
  return 0;
}

}  // namespace colav::sim
