#include "replan_command.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "colav/sim/output_file.hpp"
#include "colav/sim/replan.hpp"
#include "help_examples.hpp"

namespace colav::sim {

CLI::App* addReplanCommand(CLI::App& app, ReplanOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "replan", "What if: run the planner again over a recorded drive or a CARMEN log with other "
                "parameters, and compare its commands with the recorded ones");
  cmd->add_option("log", o.log, "A colav recording (MCAP) or a CARMEN log (told apart by content)")
      ->required()
      ->check(CLI::ExistingFile);
  addParamOptions(*cmd, o.params);
  cmd->add_flag("--recorded-params", o.recorded_params,
                "Re-plan with the parameters as recorded (each change where it happened): the "
                "recorded commands come back, bit for bit")
      ->excludes(cmd->get_option("--params"))
      ->excludes(cmd->get_option("--set"));
  cmd->add_option("--report", o.report, "Write the summary and every cycle (JSON); - for stdout");
  cmd->add_option("--csv", o.csv,
                  "Write one row per cycle: t, recorded and new v and omega, their differences, "
                  "outcomes; - for stdout");
  cmd->add_flag("-q,--quiet", o.quiet, "Print nothing but errors");
  cmd->footer(
      "Without --params, --set or --recorded-params it re-plans with the defaults.\n"
      "Exit status: 0 every cycle planned, 1 some cycle was bad input, 2 a bad file or option "
      "(or an output it cannot write).\n"
      "Examples:\n"
      "  colav-sim run " + exampleResource("scenarios/doorway.yaml") + " --record d.mcap\n"
      "  colav-sim replan d.mcap --set l_sec=0.1 --csv replan.csv\n"
      "  colav-sim replan d.mcap --recorded-params");
  return cmd;
}

int runReplanCommand(const ReplanOptions& o) {
  const auto fail = [](const std::string& message) {
    std::fprintf(stderr, "colav-sim replan: %s\n", message.c_str());
    return 2;
  };
  auto rec = readDriveLog(o.log);
  if (!rec) {
    std::fprintf(stderr, "colav-sim replan: %s\n", rec.error().message.c_str());
    return 2;
  }
  if (!rec->complete) {
    std::fprintf(stderr,
                 "colav-sim replan: warning: %s; re-planning the %zu whole cycles before it\n",
                 rec->problem.c_str(), rec->cycles.size());
  }
  std::optional<core::Params> params;
  if (!o.recorded_params) {
    auto p = resolveParams(o.params);
    if (!p) {
      std::fprintf(stderr, "colav-sim replan: %s\n", p.error().message.c_str());
      return 2;
    }
    params = p.value();
  }
  // Both outputs are opened (as temporary files beside their targets) before the work and put
  // in place together at the end: a bad --report path leaves an existing --csv as it was.
  std::optional<OutputFile> csv_file, report_file;
  if (!o.csv.empty()) {
    auto file = OutputFile::open(o.csv, "the CSV");
    if (!file) return fail(file.error().message);
    csv_file = std::move(file.value());
  }
  if (!o.report.empty()) {
    auto file = OutputFile::open(o.report, "the report");
    if (!file) return fail(file.error().message);
    report_file = std::move(file.value());
  }
  const ReplanResult r = replan(rec.value(), params);
  const ReplanSummary& s = r.summary;
  if (csv_file) {
    std::ostream& csv = csv_file->stream();
    csv.precision(17);
    csv << "t,v_recorded,omega_recorded,v_new,omega_new,dv,domega,outcome_recorded,outcome_new\n";
    for (const ReplanCycle& k : r.cycles) {
      csv << k.stamp << ',' << k.recorded.v << ',' << k.recorded.omega << ',' << k.replanned.v
          << ',' << k.replanned.omega << ',' << k.dv() << ',' << k.domega() << ','
          << core::toString(k.recorded_outcome) << ',' << core::toString(k.replanned_outcome)
          << '\n';
    }
  }
  if (report_file) {
    nlohmann::ordered_json j;
    j["log"] = o.log.string();
    j["source"] = rec->backend;
    j["complete"] = rec->complete;
    j["params"] = o.recorded_params
                      ? "recorded"
                      : (o.params.file.empty() && o.params.sets.empty() ? "defaults" : "given");
    j["cycles"] = s.cycles;
    j["identical"] = s.identical;
    j["outcome_changes"] = s.outcome_changes;
    j["bad_input"] = s.bad_input;
    j["max_dv"] = s.max_dv;
    j["max_domega"] = s.max_domega;
    j["mean_dv"] = s.mean_dv;
    j["mean_domega"] = s.mean_domega;
    j["changed_most"] = s.changed_most;
    nlohmann::ordered_json per = nlohmann::ordered_json::array();
    for (const ReplanCycle& k : r.cycles) {
      per.push_back(
          {{"t", k.stamp},
           {"recorded", {{"v", k.recorded.v}, {"vy", k.recorded.vy}, {"omega", k.recorded.omega}}},
           {"new", {{"v", k.replanned.v}, {"vy", k.replanned.vy}, {"omega", k.replanned.omega}}},
           {"outcome_recorded", core::toString(k.recorded_outcome)},
           {"outcome_new", core::toString(k.replanned_outcome)}});
    }
    j["per_cycle"] = per;
    report_file->stream() << j.dump() << '\n';
  }
  // Both checked to their last byte before either replaces its target.
  for (std::optional<OutputFile>* file : {&csv_file, &report_file}) {
    if (!*file) continue;
    if (Status st = (*file)->finish(); !st) return fail(st.error().message);
  }
  for (std::optional<OutputFile>* file : {&csv_file, &report_file}) {
    if (!*file) continue;
    if (Status st = (*file)->commit(); !st) return fail(st.error().message);
  }
  if (!o.quiet && o.report != "-") {
    std::printf("%s: %d cycles re-planned, %d identical, %d with another outcome, %d bad input; "
                "|dv| max %.3f mean %.3f m/s, |domega| max %.3f mean %.3f rad/s\n",
                o.log.filename().c_str(), s.cycles, s.identical, s.outcome_changes, s.bad_input,
                s.max_dv, s.mean_dv, s.max_domega, s.mean_domega);
  }
  return s.bad_input > 0 ? 1 : 0;
}

}  // namespace colav::sim
