// BM_Stage/<stage>/<world>: each stage of the cycle alone, on inputs taken from a moment of a
// closed-loop drive in the world (stageInputs, prepared before timing): grid building, A*,
// smoothing, the collision-free triangle, the two motion searches and the footprint sweep; and
// the floor of the grid stage (BM_Stage/grid_floor, grid_memory_floor: the same cells written
// from a list, nothing computed).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bench_registry.hpp"
#include "bench_worlds.hpp"
#include "colav/core/jump_point_search.hpp"
#include "colav/core/path_tools.hpp"

namespace colav::bench {
namespace {

using core::Cell;
using core::Vec2;

void snapshotCounters(benchmark::State& state, const StageInputs& in) {
  state.counters["v_mps"] = in.velocity.v;
  state.counters["hits"] = static_cast<double>(in.hits.size());
}

// The hits a grid benchmark draws: this scan's (the stage as it was first measured) or the
// planner's own at that moment, this scan's and the remembered ones (what the full cycle draws).
enum class GridHits { kScan, kMemory };

const std::vector<core::Hit>& gridHits(const StageInputs& in, GridHits which) {
  return which == GridHits::kScan ? in.hits : in.memory_hits;
}

double occupiedShare(const core::OccupancyGrid& grid) {
  std::size_t occupied = 0;
  for (int i = 0; i < grid.size(); ++i) occupied += grid.data()[i] >= core::kOccupied ? 1 : 0;
  return static_cast<double>(occupied) / grid.size();
}

// placeGrid, clearing the grid and drawObstacles over the hits, as Planner::buildGrid.
void gridStage(benchmark::State& state, size_t world, GridHits which) {
  const StageInputs& in = stageInputs(world);
  const core::Params& p = in.params;
  const std::vector<core::Hit>& hits = gridHits(in, which);
  core::OccupancyGrid grid(p.grid_width_cells, p.grid_height_cells, p.cell_size_m);
  std::vector<core::EllipseInfo> ellipses;
  ellipses.reserve(hits.size());
  for (auto _ : state) {
    const core::GridPlacement place = core::placeGrid(p, in.pose, in.travel, in.speed);
    grid.reset(p.grid_width_cells, p.grid_height_cells, p.cell_size_m, place.origin);
    core::drawObstacles(p, in.inflation, in.pose, hits, p.range_cutoff_m, grid, &ellipses);
    benchmark::DoNotOptimize(grid.data());
    benchmark::ClobberMemory();
  }
  snapshotCounters(state, in);
  state.counters["hits"] = static_cast<double>(hits.size());
  state.counters["ellipses"] = static_cast<double>(ellipses.size());
  state.counters["occupied_share"] = occupiedShare(grid);
}

// The floor of the grid stage: the cells of the same ellipses, listed before timing as one span
// per ellipse row (each ellipse drawn alone into a scratch grid), written once into a cleared
// grid, then the hits' own cells. Computing nothing, it is what any way of drawing them costs at
// least; the grid stage is measured against it (issue 19: at most 3x). The result is checked
// against drawObstacles' grid: a mismatch is an error, not a figure.
void gridFloor(benchmark::State& state, size_t world, GridHits which) {
  const StageInputs& in = stageInputs(world);
  const core::Params& p = in.params;
  const std::vector<core::Hit>& hits = gridHits(in, which);
  const core::GridPlacement place = core::placeGrid(p, in.pose, in.travel, in.speed);
  core::OccupancyGrid reference(p.grid_width_cells, p.grid_height_cells, p.cell_size_m,
                                place.origin);
  std::vector<core::EllipseInfo> ellipses;
  core::drawObstacles(p, in.inflation, in.pose, hits, p.range_cutoff_m, reference, &ellipses);

  struct Span {
    int start;   // first cell, as an index into the grid
    int length;  // cells
  };
  std::vector<Span> spans;
  std::vector<int> hit_cells;
  core::OccupancyGrid scratch(p.grid_width_cells, p.grid_height_cells, p.cell_size_m,
                              place.origin);
  const int w = scratch.width();
  for (const core::EllipseInfo& e : ellipses) {
    core::drawEllipse(scratch, e.center, e.axes, e.heading);
    for (int y = 0; y < scratch.height(); ++y) {
      std::uint8_t* row = scratch.data() + static_cast<size_t>(y) * w;
      int x = 0;
      while (x < w && row[x] == core::kFree) ++x;
      if (x == w) continue;
      const int x0 = x;
      while (x < w && row[x] != core::kFree) row[x++] = core::kFree;
      spans.push_back({y * w + x0, x - x0});
      while (x < w && row[x] == core::kFree) ++x;
      if (x != w) {
        state.SkipWithError("an ellipse row is not one span");
        return;
      }
    }
    const core::Cell c = scratch.cellAt(e.center);
    if (scratch.contains(c)) hit_cells.push_back(scratch.index(c));
  }

  core::OccupancyGrid grid(p.grid_width_cells, p.grid_height_cells, p.cell_size_m);
  for (auto _ : state) {
    grid.reset(p.grid_width_cells, p.grid_height_cells, p.cell_size_m, place.origin);
    std::uint8_t* cells = grid.data();
    for (const Span& s : spans) std::fill_n(cells + s.start, s.length, core::kOccupied);
    for (const int i : hit_cells) cells[i] = core::kHit;
    benchmark::DoNotOptimize(grid.data());
    benchmark::ClobberMemory();
  }
  if (!std::equal(grid.data(), grid.data() + grid.size(), reference.data())) {
    state.SkipWithError("the spans written do not give drawObstacles' grid");
    return;
  }
  std::size_t cells_written = 0;
  for (const Span& s : spans) cells_written += static_cast<std::size_t>(s.length);
  snapshotCounters(state, in);
  state.counters["hits"] = static_cast<double>(hits.size());
  state.counters["ellipses"] = static_cast<double>(ellipses.size());
  state.counters["spans"] = static_cast<double>(spans.size());
  state.counters["cells_written"] = static_cast<double>(cells_written);
  state.counters["occupied_share"] = occupiedShare(grid);
}

// A path search from the robot's cell to a far reachable cell: `astar` plain A* (GridAStar),
// `astar_jps` the planner's (JumpPointSearch: the same costs by jump points).
template <class Search>
void astarStage(benchmark::State& state, size_t world) {
  const StageInputs& in = stageInputs(world);
  Search astar;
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

// TranslationSearch on the Intel log's slowest search (its cycle 165 in BM_CarmenLog/intel): a
// goal right before the obstacle (d = d_c - margin), crept up to at the braking envelope's pace,
// from 0.13 m/s, with the default limits. The old heuristic expanded 3238 nodes here.
void translationCreep(benchmark::State& state) {
  core::TranslationGoal goal;
  goal.distance = 2.3177331739389997;
  goal.hit_distance = 2.3477341739389996;
  goal.margin = 0.03;
  goal.reaction_time = 0.15;
  goal.rest_tolerance = 0.02;
  const core::MotionLimits limits;
  const std::vector<double> omegas{-0.4, 0.0};
  core::TranslationSearch search;
  for (auto _ : state) {
    const core::MotionPlan& plan = search.search(goal, 2.0 / 15.0, omegas, limits);
    benchmark::DoNotOptimize(plan.velocities.data());
  }
  const core::MotionPlan& plan = search.search(goal, 2.0 / 15.0, omegas, limits);
  state.counters["expansions"] = plan.expansions;
  state.counters["steps"] = static_cast<double>(plan.velocities.size());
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
  // The grid stage and its floor on this scan's hits (BM_Stage/grid, BM_Stage/grid_floor) and
  // on the planner's own, remembered ones included (BM_Stage/grid_memory, .../grid_memory_floor).
  using Grid = void (*)(benchmark::State&, size_t, GridHits);
  const std::tuple<const char*, Grid, GridHits> grids[] = {
      {"grid", gridStage, GridHits::kScan},
      {"grid_floor", gridFloor, GridHits::kScan},
      {"grid_memory", gridStage, GridHits::kMemory},
      {"grid_memory_floor", gridFloor, GridHits::kMemory},
  };
  for (const auto& [stage, fn, which] : grids) {
    for (size_t i = 0; i < benchWorlds().size(); ++i) {
      const std::string name = std::string("BM_Stage/") + stage + "/" + benchWorlds()[i].name;
      benchmark::RegisterBenchmark(name.c_str(), fn, i, which)->Unit(benchmark::kMicrosecond);
    }
  }
  using Stage = void (*)(benchmark::State&, size_t);
  const std::pair<const char*, Stage> stages[] = {
      {"astar", astarStage<core::GridAStar>},
      {"astar_jps", astarStage<core::JumpPointSearch>},
      {"smooth", smoothStage},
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
  benchmark::RegisterBenchmark("BM_Stage/translation/intel_creep", translationCreep)
      ->Unit(benchmark::kMicrosecond);
}

}  // namespace colav::bench
