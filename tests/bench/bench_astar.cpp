// BM_AStar/{colav,jps,boost}/<grid>: core::GridAStar (octile heuristic) and the planner's
// core::JumpPointSearch against Boost.Graph's astar_search on the same grids and problems, with
// the same answer. Grids: the three worlds'
// grids as the planner's grid builder makes them (stageInputs: start the robot's cell, goal the
// reachable cell nearest the world's target), and the MovingAI maps arena (all its problems) and
// maze512-32-9 (every 27th problem, 297 of them, all buckets). One iteration solves every problem
// of its grid once. Everything is built before timing; once per grid, outside timing, both
// searches solve every problem and the benchmark stops with an error unless the three path costs
// agree to 1e-6 (the MovingAI optimal lengths are checked to 1e-4 and counted, not enforced).
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "bench_data.hpp"
#include "bench_registry.hpp"
#include "bench_worlds.hpp"
#include "boost_astar.hpp"
#include "colav/core/grid_astar.hpp"
#include "colav/core/jump_point_search.hpp"
#include "colav/io/movingai.hpp"

namespace colav::bench {
namespace {

using core::Cell;

constexpr size_t kMaxMovingAiProblems = 300;

struct Problem {
  Cell start;
  Cell goal;
  double optimal = -1.0;  ///< the scenario's optimal length, when known
};

struct AStarCase {
  std::string error;  ///< why the benchmark cannot run (empty: it can)
  core::OccupancyGrid grid;
  std::vector<Problem> problems;
  std::unique_ptr<BoostGridAStar> boost;
  double colav_expansions = 0.0;  ///< per search
  double jps_expansions = 0.0;    ///< per search
  double boost_examined = 0.0;    ///< per search
  double mean_cost = 0.0;
  int scen_mismatches = 0;
};

void fromWorld(const std::string& name, AStarCase& c) {
  const auto& worlds = benchWorlds();
  for (size_t i = 0; i < worlds.size(); ++i) {
    if (worlds[i].name != name) continue;
    const StageInputs& in = stageInputs(i);
    c.grid = in.grid;
    if (!c.grid.passable(in.robot_cell)) {
      c.error = name + ": the robot's cell is occupied (Boost's graph has no edges out of it)";
      return;
    }
    c.problems.push_back({in.robot_cell, in.goal_cell});
    return;
  }
  c.error = "no world named " + name;
}

void fromMovingAi(const std::string& file, AStarCase& c) {
  const std::filesystem::path dir = benchmarksDir() / "movingai";
  const std::filesystem::path map_path = dir / file, scen_path = dir / (file + ".scen");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(map_path, ec) ||
      !std::filesystem::is_regular_file(scen_path, ec)) {
    c.error = missingData(std::filesystem::is_regular_file(map_path, ec) ? scen_path : map_path);
    return;
  }
  auto map = io::readMovingAiMap(map_path);
  if (!map) {
    c.error = map.error().message;
    return;
  }
  auto scen = io::readMovingAiScen(scen_path);
  if (!scen) {
    c.error = scen.error().message;
    return;
  }
  const io::MovingAiMap& m = map.value();
  const std::vector<io::MovingAiProblem>& problems = scen.value();
  c.grid = io::toGrid(m);
  const size_t n = problems.size();
  const size_t stride = std::max<size_t>(1, (n + kMaxMovingAiProblems - 1) / kMaxMovingAiProblems);
  for (size_t i = 0; i < n; i += stride) {
    const io::MovingAiProblem& p = problems[i];
    if (p.start_x == p.goal_x && p.start_y == p.goal_y) continue;
    c.problems.push_back(
        {io::toCell(m, p.start_x, p.start_y), io::toCell(m, p.goal_x, p.goal_y), p.optimal_length});
  }
}

// Both searches on every problem, outside timing: the same cost or an error.
void crossCheck(const std::string& name, AStarCase& c) {
  core::GridAStar astar;
  core::JumpPointSearch jps;
  std::vector<Cell> path;
  double colav_exp = 0, jps_exp = 0, boost_exp = 0, cost_sum = 0;
  for (size_t k = 0; k < c.problems.size(); ++k) {
    const Problem& p = c.problems[k];
    const core::AStarResult r =
        astar.search(c.grid, p.start, p.goal, core::Heuristic::kOctile, path);
    const core::AStarResult j =
        jps.search(c.grid, p.start, p.goal, core::Heuristic::kOctile, path);
    double boost_cost = 0;
    int examined = 0;
    const bool boost_found = c.boost->search(p.start, p.goal, path, &boost_cost, &examined);
    const std::string where = name + " problem " + std::to_string(k) + " (" +
                              std::to_string(p.start.x) + "," + std::to_string(p.start.y) +
                              ") -> (" + std::to_string(p.goal.x) + "," + std::to_string(p.goal.y) +
                              ")";
    if (!r.reached_goal || !j.reached_goal || !boost_found) {
      c.error = where + ": goal not reached (colav " + std::to_string(r.reached_goal) + ", boost " +
                std::to_string(boost_found) + ")";
      return;
    }
    if (std::abs(r.cost - boost_cost) > 1e-6 || std::abs(j.cost - boost_cost) > 1e-6) {
      c.error = where + ": path costs disagree, colav " + std::to_string(r.cost) + ", jps " +
                std::to_string(j.cost) + ", boost " + std::to_string(boost_cost);
      return;
    }
    if (p.optimal >= 0 && std::abs(r.cost - p.optimal) > 1e-4) ++c.scen_mismatches;
    colav_exp += r.expansions;
    jps_exp += j.expansions;
    boost_exp += examined;
    cost_sum += r.cost;
  }
  const double n = static_cast<double>(c.problems.size());
  c.colav_expansions = colav_exp / n;
  c.jps_expansions = jps_exp / n;
  c.boost_examined = boost_exp / n;
  c.mean_cost = cost_sum / n;
}

AStarCase& astarCase(const std::string& name) {
  static std::map<std::string, std::unique_ptr<AStarCase>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  slot = std::make_unique<AStarCase>();
  AStarCase& c = *slot;
  if (name == "arena") {
    fromMovingAi("arena.map", c);
  } else if (name == "maze512") {
    fromMovingAi("maze512-32-9.map", c);
  } else {
    fromWorld(name, c);
  }
  if (c.error.empty() && c.problems.empty()) c.error = name + ": no problems";
  if (!c.error.empty()) return c;
  c.boost = std::make_unique<BoostGridAStar>(c.grid);
  crossCheck(name, c);
  return c;
}

void commonCounters(benchmark::State& state, const AStarCase& c, double expansions) {
  const double n = static_cast<double>(c.problems.size());
  state.counters["searches"] = n;
  state.counters["expansions"] = expansions;
  state.counters["mean_cost"] = c.mean_cost;
  state.counters["scen_mismatches"] = c.scen_mismatches;
  state.counters["per_search"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <class Search>
void colavAStar(benchmark::State& state, const std::string& name) {
  const AStarCase& c = astarCase(name);
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  Search astar;
  std::vector<Cell> path;
  (void)astar.search(c.grid, c.problems[0].start, c.problems[0].goal, core::Heuristic::kOctile,
                     path);  // sizes its buffers
  for (auto _ : state) {
    double sum = 0;
    for (const Problem& p : c.problems) {
      sum += astar.search(c.grid, p.start, p.goal, core::Heuristic::kOctile, path).cost;
    }
    benchmark::DoNotOptimize(sum);
  }
  commonCounters(state, c,
                 std::is_same_v<Search, core::GridAStar> ? c.colav_expansions : c.jps_expansions);
}

void boostAStar(benchmark::State& state, const std::string& name) {
  AStarCase& c = astarCase(name);
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  BoostGridAStar& boost = *c.boost;
  std::vector<Cell> path;
  path.reserve(static_cast<size_t>(c.grid.size()));
  int examined = 0;
  for (auto _ : state) {
    double sum = 0;
    for (const Problem& p : c.problems) {
      double cost = 0;
      boost.search(p.start, p.goal, path, &cost, &examined);
      sum += cost;
    }
    benchmark::DoNotOptimize(sum);
  }
  commonCounters(state, c, c.boost_examined);
  state.counters["edges"] = static_cast<double>(boost.edges());
}

}  // namespace

void registerAStarBenchmarks() {
  std::vector<std::string> grids;
  for (const WorldCase& w : benchWorlds()) grids.push_back(w.name);
  grids.emplace_back("arena");
  grids.emplace_back("maze512");
  for (const std::string& g : grids) {
    benchmark::RegisterBenchmark(("BM_AStar/colav/" + g).c_str(), colavAStar<core::GridAStar>, g)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_AStar/jps/" + g).c_str(),
                                 colavAStar<core::JumpPointSearch>, g)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_AStar/boost/" + g).c_str(), boostAStar, g)
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace colav::bench
