#include "scenario_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <yaml-cpp/yaml.h>

#include "colav/io/yaml_reader.hpp"
#include "colav/sim/report.hpp"

namespace colav::sim {
namespace {

/// Where the key `name` is in the parameter file, or a null mark when it has none.
YAML::Mark keyMark(const std::filesystem::path& file, const std::string& name) {
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    if (!root.IsMap()) return YAML::Mark::null_mark();
    for (const auto& kv : root) {
      if (kv.first.IsScalar() && kv.first.Scalar() == name) return kv.first.Mark();
    }
  } catch (const YAML::Exception&) {  // read once already; a second reading that fails blames none
  }
  return YAML::Mark::null_mark();
}

/// `problem` (a parameter that loosens one of the robot's limits: "parameter 'max_v' (2 m/s)
/// must not exceed ...") said of whatever set it last: a --set, a line of the parameter file,
/// or else the scenario.
std::string blameRobotLimit(const std::string& problem, const std::filesystem::path& scenario_file,
                            const ParamOptions& options) {
  const size_t open = problem.find('\'');
  const size_t close = open == std::string::npos ? open : problem.find('\'', open + 1);
  const std::string name =
      close == std::string::npos ? std::string() : problem.substr(open + 1, close - open - 1);
  for (auto set = options.sets.rbegin(); !name.empty() && set != options.sets.rend(); ++set) {
    if (set->starts_with(name + "=")) return "--set " + *set + ": " + problem;
  }
  if (!name.empty() && !options.file.empty()) {
    if (const YAML::Mark mark = keyMark(options.file, name); !mark.is_null()) {
      // The one format of YAML errors (FILE:LINE:COL: key: what).
      return io::yamlError(options.file.string(), mark, name,
                           problem + " (the robot of " + scenario_file.string() + ")")
          .message;
    }
  }
  return scenario_file.string() + ": " + problem;
}

}  // namespace

Result<RunSetup> loadRunSetup(const std::filesystem::path& scenario_file,
                              const ParamOptions& param_options,
                              const std::filesystem::path& path_lengths) {
  auto scenario = loadScenario(scenario_file);
  if (!scenario) return scenario.error();
  RunSetup setup{std::move(scenario.value()), {}};
  auto params = resolveParams(param_options, setup.scenario.params);
  if (!params) return params.error();
  if (Status st = checkParamsAgainstRobot(params.value(), setup.scenario.robot); !st) {
    return Error{blameRobotLimit(st.error().message, scenario_file, param_options)};
  }
  setup.params = std::move(params.value());
  if (!setup.scenario.reference_path_length_m) {
    auto reference = referencePathLength(scenario_file, path_lengths);
    if (!reference) return reference.error();
    setup.scenario.reference_path_length_m = reference.value();
  }
  return setup;
}

void printCycleHeader() {
  std::printf("%6s %22s %6s %6s %15s %6s %5s %8s  %s\n", "t [s]", "pose x y theta", "v", "omega",
              "outcome", "path", "reuse", "cycle us", "grid/search/smooth/command us");
}

void printCycle(const SensorFrame& frame, const core::StepResult& r, bool verbose) {
  const core::Diagnostics& d = r.diagnostics;
  const core::StageTimes& st = d.times;
  std::printf("%6.1f %7.2f %6.2f %7.2f %6.2f %6.2f %15s %5.1fm %5s %8.0f  %.0f/%.0f/%.0f/%.0f\n",
              frame.stamp_s, frame.pose.x, frame.pose.y, frame.pose.theta, r.command.v,
              r.command.omega, std::string(core::toString(r.outcome)).c_str(),
              core::pathLength(d.smoothed_path), d.path_reused ? "yes" : "no", st.total_us,
              st.grid_us, st.search_us, st.smooth_us, st.command_us);
  if (!verbose) return;
  const core::CollisionTriangle& tri = d.triangle;
  std::printf("       A* %d cells, rotation %d and translation %d nodes; target (%.2f, %.2f)%s%s, "
              "planned (%.2f, %.2f)%s; obstacle ahead %.2f m, triangle d_c %.2f d_p %.2f "
              "alpha %.2f to way-point %d of %zu%s%s\n",
              d.astar_expansions, d.rotation_expansions, d.translation_expansions,
              d.local_target.x(), d.local_target.y(), d.target_in_grid ? " in grid" : "",
              d.target_relocated ? " relocated" : "", d.planned.v, d.planned.omega,
              d.command_replaced ? " replaced" : "", tri.hit_distance, tri.d_c, tri.d_p,
              tri.alpha, tri.visible_index, d.smoothed_path.size(), r.message.empty() ? "" : ": ",
              r.message.c_str());
  if (!d.smoothed_path.empty()) {
    std::printf("       smoothed path:");
    const size_t n = std::min<size_t>(d.smoothed_path.size(), 4);
    for (size_t i = 0; i < n; ++i) {
      std::printf(" (%.2f, %.2f)", d.smoothed_path[i].x(), d.smoothed_path[i].y());
    }
    std::printf("%s\n", d.smoothed_path.size() > n ? " ..." : "");
  }
  if (r.outcome == core::Outcome::kEscaping) {
    std::printf("       escape towards %.2f rad (%s), %.2f m of room, clearance now %.3f m\n",
                d.escape.direction, d.escape.backward ? "backwards" : "forwards", d.escape.room,
                d.sweep.clearance_now);
  }
}

std::string summaryLine(const RunReport& r) {
  char buf[512];
  const double rtf = r.wall_time_s > 0 ? r.time_s / r.wall_time_s : 0.0;
  std::string clearance = std::isfinite(r.min_clearance_m)
                              ? std::to_string(r.min_clearance_m).substr(0, 5) + " m"
                              : "none near";
  std::snprintf(buf, sizeof buf,
                "%s: %s at %.2f s (%s), %.2f m driven, min clearance %s, %d cycles "
                "(p50 %.0f us, max %.0f us), %d replans, %d escapes, %.0fx real time",
                r.scenario.c_str(), std::string(toString(r.outcome)).c_str(), r.time_s,
                r.metExpectation() ? "as expected" : "NOT as expected", r.path_length_m,
                clearance.c_str(), r.cycles, r.cycle_us.p50, r.cycle_us.max, r.replans, r.escapes,
                rtf);
  std::string line = buf;
  if (r.reference_path_length_m) {
    std::snprintf(buf, sizeof buf, ", BARN score %.3f (2022 scale %.3f)", *r.barnScore(2.0),
                  *r.barnScore(4.0));
    line += buf;
  }
  if (!r.message.empty() && r.outcome != RunOutcome::kReached) line += " — " + r.message;
  return line;
}

}  // namespace colav::sim
