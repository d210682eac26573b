#include "bench_worlds.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>

#include "colav/core/path_tools.hpp"

namespace colav::bench {
namespace {

using core::Cell;
using core::Vec2;
using test::SyntheticWorld;

void addRoom(SyntheticWorld& w, double half) {
  w.addWall({-half, -half}, {half, -half});
  w.addWall({half, -half}, {half, half});
  w.addWall({half, half}, {-half, half});
  w.addWall({-half, half}, {-half, -half});
}

WorldCase emptyRoom() {
  WorldCase c;
  c.name = "empty_room";
  addRoom(c.world, 4.0);
  c.start = {-3.0, -3.0, 0.0};  // facing along x: the robot turns 45 degrees first
  c.target = {{3.0, 3.0, 0.0}, false};
  return c;
}

WorldCase hallwayDoor() {
  WorldCase c;
  c.name = "hallway_door";
  SyntheticWorld& w = c.world;
  w.addWall({-3, -1}, {4, -1});  // the hallway, 2 m wide, along x
  w.addWall({-3, 1}, {4, 1});
  w.addWall({-3, -1}, {-3, 1});
  w.addWall({4, -2}, {4, -0.5});  // its end wall, with a 1 m door between y = -0.5 and 0.5
  w.addWall({4, 0.5}, {4, 2});
  w.addWall({4, -2}, {8, -2});  // the 4 x 4 m room behind the door
  w.addWall({4, 2}, {8, 2});
  w.addWall({8, -2}, {8, 2});
  c.start = {-2.0, 0.0, 0.0};
  c.target = {{6.5, 0.0, 0.0}, false};
  return c;
}

// A disk of `radius` can get from a to b in the room (5 cm lattice, 8-connected).
bool passableFor(const SyntheticWorld& w, double half_room, const Vec2& a, const Vec2& b,
                 double radius) {
  const double cs = 0.05;
  const int n = static_cast<int>(std::ceil(2.0 * half_room / cs));
  auto centre = [&](int i) { return -half_room + (i + 0.5) * cs; };
  auto is_free = [&](int x, int y) {
    const Vec2 p{centre(x), centre(y)};
    const double inner = half_room - 0.05;  // walls are 10 cm thick
    if (std::abs(p.x()) > inner - radius || std::abs(p.y()) > inner - radius) return false;
    return std::all_of(w.circles.begin(), w.circles.end(), [&](const SyntheticWorld::Circle& c) {
      return (p - c.center).norm() - c.radius > radius;
    });
  };
  auto cellOf = [&](const Vec2& p) {
    return Cell{std::clamp(static_cast<int>(std::floor((p.x() + half_room) / cs)), 0, n - 1),
                std::clamp(static_cast<int>(std::floor((p.y() + half_room) / cs)), 0, n - 1)};
  };
  const Cell s = cellOf(a), t = cellOf(b);
  if (!is_free(s.x, s.y) || !is_free(t.x, t.y)) return false;
  std::vector<std::uint8_t> seen(static_cast<size_t>(n) * static_cast<size_t>(n), 0);
  std::vector<Cell> queue{s};
  seen[static_cast<size_t>(s.y * n + s.x)] = 1;
  for (size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    if (c == t) return true;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = c.x + dx, y = c.y + dy;
        if (x < 0 || y < 0 || x >= n || y >= n) continue;
        const size_t i = static_cast<size_t>(y * n + x);
        if (seen[i] != 0 || !is_free(x, y)) continue;
        seen[i] = 1;
        queue.push_back({x, y});
      }
    }
  }
  return false;
}

WorldCase cluttered() {
  WorldCase c;
  c.name = "cluttered";
  c.start = {-3.0, -3.0, 0.0};
  c.target = {{3.0, 3.0, 0.0}, false};
  const double half = 4.0, inner = half - 0.05;
  const Vec2 start = c.start.position(), goal = c.target.pose.position();
  // The first seed from 1 whose field lets a disk of the Jackal's circumradius (0.333 m, with
  // a little margin) through from the start to the goal. Uniform numbers come from the raw
  // mt19937 output (its sequence is fixed by the standard; the distributions' are not).
  for (std::uint32_t seed = 1; seed < 1000; ++seed) {
    SyntheticWorld w;
    addRoom(w, half);
    std::mt19937 gen(seed);
    auto uniform = [&gen](double lo, double hi) {
      return lo + (hi - lo) * (static_cast<double>(gen()) / 4294967296.0);
    };
    while (w.circles.size() < 40) {
      const double r = uniform(0.05, 0.3);
      const Vec2 p{uniform(-inner + r, inner - r), uniform(-inner + r, inner - r)};
      // Keep the start and the goal free: nothing within 0.8 m of either.
      if ((p - start).norm() < r + 0.8 || (p - goal).norm() < r + 0.8) continue;
      w.circles.push_back({p, r});
    }
    if (passableFor(w, half, start, goal, 0.36)) {
      c.world = std::move(w);
      return c;
    }
  }
  throw std::runtime_error("colav-bench: no passable cluttered room among the seeds tried");
}

}  // namespace

const std::vector<WorldCase>& benchWorlds() {
  static const std::vector<WorldCase> worlds = {emptyRoom(), hallwayDoor(), cluttered()};
  return worlds;
}

core::Params benchParams() {
  core::Params p;  // the defaults are the brief's: 200 x 200 cells of 5 cm
  p.grid_width_cells = 200;
  p.grid_height_cells = 200;
  p.cell_size_m = 0.05;
  return p;
}

core::LaserScan benchScan() {
  return core::LaserScan::uniform(360, 2.0 * M_PI, 10.0);
}

Drive::Drive(const WorldCase& world, const core::Params& params)
    : world_(&world), params_(params), scan_(benchScan()) {
  restart();
}

void Drive::restart() {
  pose_ = world_->start;
  vel_ = {};
  t_ = 0.0;
  cycles_ = 0;
}

const core::LaserScan& Drive::sense() {
  world_->world.scan(pose_, scan_);
  return scan_;
}

void Drive::advance(const core::Command& command) {
  const double dt = params_.dt_s;
  constexpr int kSubsteps = 10;
  for (int k = 0; k < kSubsteps; ++k) {
    vel_ = test::applyCommand(vel_, command, params_.max_acc_v_mps2, params_.max_acc_omega_radps2,
                              dt / kSubsteps);
    pose_ = core::integrate(pose_, vel_, dt / kSubsteps);
  }
  t_ += dt;
  ++cycles_;
}

Cell nearestReachable(const core::OccupancyGrid& grid, Cell start, const Vec2& toward) {
  const int w = grid.width();
  std::vector<std::uint8_t> seen(static_cast<size_t>(grid.size()), 0);
  std::vector<int> queue{grid.index(start)};
  seen[static_cast<size_t>(grid.index(start))] = 1;
  Cell best = start;
  double best_d = (grid.center(start) - toward).squaredNorm();
  for (size_t head = 0; head < queue.size(); ++head) {
    const Cell c = grid.cellOf(queue[head]);
    const double d = (grid.center(c) - toward).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = c;
    }
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const Cell n{c.x + dx, c.y + dy};
        if (!grid.passable(n)) continue;
        if (dx != 0 && dy != 0 &&
            (!grid.passable(c.x + dx, c.y) || !grid.passable(c.x, c.y + dy))) {
          continue;  // no corner cutting, as in A*
        }
        const size_t i = static_cast<size_t>(n.y * w + n.x);
        if (seen[i] != 0) continue;
        seen[i] = 1;
        queue.push_back(static_cast<int>(i));
      }
    }
  }
  return best;
}

namespace {

double approach(double from, double to, double max_delta) {
  return from + std::clamp(to - from, -max_delta, max_delta);
}

StageInputs prepareStages(const WorldCase& wc) {
  StageInputs in;
  in.params = benchParams();
  const core::Params& p = in.params;

  // Drive closed loop for a while, so that the robot is moving.
  core::Planner planner(p);
  Drive drive(wc, p);
  core::Command last;
  for (int k = 0; k < kSnapshotCycles; ++k) {
    drive.sense();
    last =
        planner.step(drive.time(), drive.scan(), drive.pose(), drive.velocity(), wc.target).command;
    drive.advance(last);
  }
  in.pose = drive.pose();
  in.velocity = drive.velocity();
  in.last_command = last;
  in.scan = drive.sense();
  // One more cycle on this scan: the ellipses the planner draws are those of its memory's hits.
  for (const core::EllipseInfo& e :
       planner.step(drive.time(), in.scan, in.pose, in.velocity, wc.target).diagnostics.ellipses) {
    in.memory_hits.push_back({e.center, 0.0});
  }
  const core::Pose2& pose = in.pose;
  const core::Velocity& vel = in.velocity;

  // The scan's hits in the odometry frame, as Planner::integrateScan makes them.
  for (size_t i = 0; i < in.scan.ranges.size(); ++i) {
    const double r = in.scan.ranges[i];
    if (!std::isfinite(r) || r <= 0.0 || r > in.scan.max_range_m) continue;
    const double a = pose.theta + in.scan.angles[i];
    in.hits.push_back({{pose.x + r * std::cos(a), pose.y + r * std::sin(a)}, 0.0});
    in.points.push_back(in.hits.back().point);
  }
  in.inflation = {std::min(std::hypot(vel.v, vel.vy), std::hypot(last.v, last.vy)),
                  std::min(std::abs(vel.omega), std::abs(last.omega)), p.l_sec_m, p.k_v, p.k_omega};
  in.travel = Vec2{std::cos(pose.theta), std::sin(pose.theta)};
  if (vel.v < 0) in.travel = -in.travel;
  in.speed = std::hypot(vel.v, vel.vy);

  const core::GridPlacement place = core::placeGrid(p, pose, in.travel, in.speed);
  in.grid.reset(p.grid_width_cells, p.grid_height_cells, p.cell_size_m, place.origin);
  core::drawObstacles(p, in.inflation, pose, in.hits, p.range_cutoff_m, in.grid, nullptr);
  in.robot_cell = place.robot;

  // A far goal: the reachable cell nearest the world's target.
  const Vec2 robot = pose.position();
  const Vec2 target = wc.target.pose.position();
  in.goal_cell = nearestReachable(in.grid, in.robot_cell, target);
  in.goal_is_final = in.goal_cell == in.grid.cellAt(target);
  in.goal = in.goal_is_final ? target : in.grid.center(in.goal_cell);
  core::GridAStar astar;
  const core::AStarResult ar =
      astar.search(in.grid, in.robot_cell, in.goal_cell, p.heuristic, in.cells);
  in.astar_expansions = ar.expansions;
  core::cellsToPoints(in.grid, in.cells, in.raw_path);
  if (in.raw_path.size() < 2) throw std::runtime_error("colav-bench: no path in " + wc.name);
  in.raw_path.front() = robot;
  if (ar.reached_goal) in.raw_path.back() = in.goal;

  in.smoothed_path = in.raw_path;
  core::thinPath(in.grid, in.smoothed_path, p.smooth_stride_cells * p.cell_size_m);
  core::smoothPath(in.grid, p.eps_max_cells, in.smoothed_path);

  // The command, as Planner::driveCommand makes it for a differential robot.
  core::buildTriangle(in.grid, robot, pose.theta, in.smoothed_path, in.triangle);
  const core::CollisionTriangle& tri = in.triangle;
  in.limits = core::motionLimits(p);
  core::RotationSearch rotation;
  in.rotation = rotation.search(tri.alpha, vel.omega, in.limits);
  core::TranslationGoal& goal = in.translation_goal;
  goal.distance = std::min(tri.d_p, tri.d_c - p.margin_m);
  goal.hit_distance = tri.hit_distance;
  goal.margin = p.margin_m;
  goal.reaction_time = p.reactionTime();
  goal.arrive_at_rest =
      in.goal_is_final && tri.visible_index + 1 == static_cast<int>(in.smoothed_path.size());
  goal.rest_tolerance = std::max(0.5 * p.goal_tolerance_m, 0.02);
  in.v0 = std::max(vel.v, 0.0);
  core::TranslationSearch translation;
  in.translation = translation.search(goal, in.v0, in.rotation.velocities, in.limits);
  in.command.omega =
      in.rotation.velocities.empty()
          ? (in.rotation.reached ? 0.0
                                 : approach(vel.omega, 0.0, in.limits.acc_omega * in.limits.dt))
          : in.rotation.velocities.front();
  in.command.v = in.translation.velocities.empty()
                     ? std::max(approach(in.v0, 0.0, in.limits.acc_v * in.limits.dt), 0.0)
                     : in.translation.velocities.front();

  in.sweep.hold_s = p.reactionTime();
  in.sweep.acc_v = p.max_acc_v_mps2;
  in.sweep.acc_omega = p.max_acc_omega_radps2;
  in.footprint = core::footprintOf(p);
  return in;
}

}  // namespace

const StageInputs& stageInputs(size_t world_index) {
  static std::array<std::unique_ptr<StageInputs>, 3> cache;
  const auto& worlds = benchWorlds();
  if (world_index >= worlds.size() || world_index >= cache.size()) {
    throw std::out_of_range("colav-bench: no world " + std::to_string(world_index));
  }
  auto& slot = cache[world_index];
  if (!slot) slot = std::make_unique<StageInputs>(prepareStages(worlds[world_index]));
  return *slot;
}

}  // namespace colav::bench
