// BM_Stage/<stage>/<world>: each stage of the cycle alone, on inputs taken from a moment of a
// closed-loop drive in the world (stageInputs, prepared before timing): grid building, A*,
// smoothing, the collision-free triangle, the two motion searches and the footprint sweep.
#include <benchmark/benchmark.h>

#include <string>
#include <utility>
#include <vector>

#include "bench_registry.hpp"
#include "bench_worlds.hpp"
#include "colav/core/path_tools.hpp"

namespace colav::bench {
namespace {

using core::Cell;
using core::Vec2;

void snapshotCounters(benchmark::State& state, const StageInputs& in) {
  state.counters["v_mps"] = in.velocity.v;
  state.counters["hits"] = static_cast<double>(in.hits.size());
}

// placeGrid, clearing the grid and drawObstacles over the scan's hits, as Planner::buildGrid.
void gridStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  const core::Params& p = in.params;
  core::OccupancyGrid grid(p.grid_width_cells, p.grid_height_cells, p.cell_size_m);
  std::vector<core::EllipseInfo> ellipses;
  ellipses.reserve(in.hits.size());
  for (auto _ : state) {
    const core::GridPlacement place = core::placeGrid(p, in.pose, in.travel, in.speed);
    grid.reset(p.grid_width_cells, p.grid_height_cells, p.cell_size_m, place.origin);
    core::drawObstacles(p, in.inflation, in.pose, in.hits, p.range_cutoff_m, grid, &ellipses);
    benchmark::DoNotOptimize(grid.data());
    benchmark::ClobberMemory();
  }
  snapshotCounters(state, in);
  std::size_t occupied = 0;
  for (int i = 0; i < grid.size(); ++i) occupied += grid.data()[i] >= core::kOccupied ? 1 : 0;
  state.counters["occupied_share"] = static_cast<double>(occupied) / grid.size();
}

// GridAStar::search from the robot's cell to a far reachable cell.
void astarStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  core::GridAStar astar;
  std::vector<Cell> cells;
  cells.reserve(4096);
  core::AStarResult r;
  for (auto _ : state) {
    r = astar.search(in.grid, in.robot_cell, in.goal_cell, in.params.heuristic, cells);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(cells.data());
  }
  snapshotCounters(state, in);
  state.counters["expansions"] = r.expansions;
  state.counters["path_cells"] = static_cast<double>(cells.size());
}

// The planner's copy of the raw path, thinPath and smoothPath.
void smoothStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  const core::Params& p = in.params;
  std::vector<Vec2> path;
  path.reserve(in.raw_path.size());
  for (auto _ : state) {
    path.assign(in.raw_path.begin(), in.raw_path.end());
    core::thinPath(in.grid, path, p.smooth_stride_cells * p.cell_size_m);
    core::smoothPath(in.grid, p.eps_max_cells, path);
    benchmark::DoNotOptimize(path.data());
    benchmark::ClobberMemory();
  }
  state.counters["raw_points"] = static_cast<double>(in.raw_path.size());
  state.counters["smoothed_points"] = static_cast<double>(path.size());
}

// buildTriangle on the smoothed path.
void triangleStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  core::CollisionTriangle tri;
  for (auto _ : state) {
    const bool ok =
        core::buildTriangle(in.grid, in.pose.position(), in.pose.theta, in.smoothed_path, tri);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(tri);
  }
  state.counters["d_c_m"] = tri.d_c;
  state.counters["alpha_rad"] = tri.alpha;
}

// RotationSearch towards p_w.
void rotationStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  core::RotationSearch search;
  for (auto _ : state) {
    const core::MotionPlan& plan = search.search(in.triangle.alpha, in.velocity.omega, in.limits);
    benchmark::DoNotOptimize(plan.velocities.data());
  }
  const core::MotionPlan& plan = search.search(in.triangle.alpha, in.velocity.omega, in.limits);
  state.counters["expansions"] = plan.expansions;
  state.counters["steps"] = static_cast<double>(plan.velocities.size());
}

// TranslationSearch with the rotation sequence fixed.
void translationStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  core::TranslationSearch search;
  for (auto _ : state) {
    const core::MotionPlan& plan =
        search.search(in.translation_goal, in.v0, in.rotation.velocities, in.limits);
    benchmark::DoNotOptimize(plan.velocities.data());
  }
  const core::MotionPlan& plan =
      search.search(in.translation_goal, in.v0, in.rotation.velocities, in.limits);
  state.counters["expansions"] = plan.expansions;
  state.counters["steps"] = static_cast<double>(plan.velocities.size());
  state.counters["distance_m"] = in.translation_goal.distance;
}

// FootprintChecker::sweep of the chosen command against the scan's hits.
void footprintStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  core::FootprintChecker checker;
  core::SweepResult r;
  for (auto _ : state) {
    r = checker.sweep(in.footprint, in.pose, in.velocity, in.command, in.sweep, in.points);
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] = r.samples;
  state.counters["points"] = static_cast<double>(in.points.size());
  state.counters["cmd_v_mps"] = in.command.v;
}

}  // namespace

void registerStageBenchmarks() {
  using Stage = void (*)(benchmark::State&, size_t);
  const std::pair<const char*, Stage> stages[] = {
      {"grid", gridStage},           {"astar", astarStage},       {"smooth", smoothStage},
      {"triangle", triangleStage},   {"rotation", rotationStage}, {"translation", translationStage},
      {"footprint", footprintStage},
  };
  const auto& worlds = benchWorlds();
  for (const auto& [stage, fn] : stages) {
    for (size_t i = 0; i < worlds.size(); ++i) {
      const std::string name = std::string("BM_Stage/") + stage + "/" + worlds[i].name;
      benchmark::RegisterBenchmark(name.c_str(), fn, i)->Unit(benchmark::kMicrosecond);
    }
  }
}

}  // namespace colav::bench
