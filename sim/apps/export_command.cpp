#include "export_command.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

#include "colav/sim/output_file.hpp"
#include "colav/sim/recording.hpp"
#include "help_examples.hpp"

namespace colav::sim {

CLI::App* addExportCommand(CLI::App& app, ExportOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a recorded drive's per-cycle numbers as CSV, for a spreadsheet or Python");
  cmd->add_option("log", o.log, "A colav recording (MCAP) or a CARMEN log")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--csv", o.csv, "The CSV file; - for stdout")->required();
  cmd->footer(
      "Columns: t, x, y, theta, v, vy, omega (the robot's), the command sent and the planner's "
      "(v, vy, omega each), outcome, stage times (us), beams, invalid beams, parameter set.\n"
      "Exit status: 0 written (a recording cut short exports its whole cycles, with a warning), "
      "2 a file that does not read or a CSV it cannot write.\n"
      "Examples:\n"
      "  colav-sim run " + exampleResource("scenarios/doorway.yaml") + " --record d.mcap\n"
      "  colav-sim export d.mcap --csv d.csv");
  return cmd;
}

int runExportCommand(const ExportOptions& o) {
  auto rec = readDriveLog(o.log);
  if (!rec) {
    std::fprintf(stderr, "colav-sim export: %s\n", rec.error().message.c_str());
    return 2;
  }
  if (!rec->complete) {
    std::fprintf(stderr,
                 "colav-sim export: warning: %s; exporting the %zu whole cycles before it\n",
                 rec->problem.c_str(), rec->cycles.size());
  }
  auto file = OutputFile::open(o.csv, "the CSV");
  if (!file) {
    std::fprintf(stderr, "colav-sim export: %s\n", file.error().message.c_str());
    return 2;
  }
  std::ostream& out = file->stream();
  out.precision(17);
  out << "t,x,y,theta,v,vy,omega,cmd_v,cmd_vy,cmd_omega,planner_v,planner_vy,planner_omega,"
         "outcome,grid_us,search_us,smooth_us,command_us,total_us,beams,invalid_beams,"
         "params_index\n";
  for (const RecordedCycle& c : rec->cycles) {
    const SensorFrame& f = c.frame;
    int invalid = 0;
    for (const double r : f.scan.ranges) invalid += !std::isfinite(r);
    out << f.stamp_s << ',' << f.pose.x << ',' << f.pose.y << ',' << f.pose.theta << ','
        << f.velocity.v << ',' << f.velocity.vy << ',' << f.velocity.omega << ',' << c.command.v
        << ',' << c.command.vy << ',' << c.command.omega << ',' << c.planner_command.v << ','
        << c.planner_command.vy << ',' << c.planner_command.omega << ','
        << core::toString(c.outcome) << ',' << c.times.grid_us << ',' << c.times.search_us << ','
        << c.times.smooth_us << ',' << c.times.command_us << ',' << c.times.total_us << ','
        << f.scan.ranges.size() << ',' << invalid << ',' << c.params_index << '\n';
  }
  if (Status st = file->commit(); !st) {
    std::fprintf(stderr, "colav-sim export: %s\n", st.error().message.c_str());
    return 2;
  }
  return 0;
}

}  // namespace colav::sim
