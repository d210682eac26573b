// The synthetic worlds of colav-bench and what the benchmarks prepare from them before timing.
#pragma once

#include <string>
#include <vector>

#include "colav/core/planner.hpp"
#include "fixtures/synthetic_world.hpp"

namespace colav::bench {

/// One benchmark world: an exact laser over circles and boxes, a start and a goal.
struct WorldCase {
  std::string name;
  test::SyntheticWorld world;
  core::Pose2 start;
  core::Target target;
};

/// The three worlds, built once: `empty_room` (8 x 8 m), `hallway_door` (a 2 m hallway whose
/// end wall has a 1 m door into a room) and `cluttered` (40 seeded cylinders in an 8 x 8 m room).
[[nodiscard]] const std::vector<WorldCase>& benchWorlds();

/// The planner's defaults: a 200 x 200 grid of 5 cm cells.
[[nodiscard]] core::Params benchParams();

/// 360 beams over 360 degrees, 10 m range.
[[nodiscard]] core::LaserScan benchScan();

/// A robot driven by the planner's commands in a world with ideal kinematics, as in
/// tests/core/planner_drive_test.cpp: the command is approached at the acceleration limits in
/// ten sub-steps per cycle.
class Drive {
 public:
  Drive(const WorldCase& world, const core::Params& params);
  /// Back to the start, at rest, at time 0.
  void restart();
  /// The scan at the current pose.
  const core::LaserScan& sense();
  /// Drives one cycle of `params.dt_s` towards `command`.
  void advance(const core::Command& command);

  [[nodiscard]] const core::Pose2& pose() const { return pose_; }
  [[nodiscard]] const core::Velocity& velocity() const { return vel_; }
  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] int cycles() const { return cycles_; }
  [[nodiscard]] const core::LaserScan& scan() const { return scan_; }

 private:
  const WorldCase* world_;
  core::Params params_;
  core::LaserScan scan_;
  core::Pose2 pose_;
  core::Velocity vel_;
  double t_ = 0.0;
  int cycles_ = 0;
};

/// The inputs of every stage, for one moment of a closed-loop drive (the robot moving, so the
/// ellipses are velocity-grown), computed with the same calls the planner makes.
struct StageInputs {
  core::Params params;
  core::Pose2 pose;
  core::Velocity velocity;
  core::Command last_command;  ///< the planner's previous command
  core::LaserScan scan;

  // Grid building.
  std::vector<core::Hit> hits;     ///< this scan's hits, odometry frame
  /// The hits the planner's own grid is drawn from at this moment: this scan's and the
  /// remembered ones (HitMemory), as the full cycle draws them.
  std::vector<core::Hit> memory_hits;
  std::vector<core::Vec2> points;  ///< the same hits as points (footprint check)
  core::Inflation inflation;
  core::Vec2 travel = core::Vec2::Zero();
  double speed = 0.0;

  // A*: from the robot's cell to the free cell nearest the world's target that it can reach.
  core::OccupancyGrid grid;
  core::Cell robot_cell;
  core::Cell goal_cell;
  core::Vec2 goal = core::Vec2::Zero();
  bool goal_is_final = false;  ///< the goal cell holds the world's target itself
  std::vector<core::Cell> cells;
  int astar_expansions = 0;

  // Smoothing, triangle, motion searches, footprint check.
  std::vector<core::Vec2> raw_path;
  std::vector<core::Vec2> smoothed_path;
  core::CollisionTriangle triangle;
  core::MotionLimits limits;
  core::MotionPlan rotation;
  core::TranslationGoal translation_goal;
  double v0 = 0.0;
  core::MotionPlan translation;
  core::Command command;
  core::SweepSettings sweep;
  core::Footprint footprint;
};

/// How many closed-loop cycles from the start the stage inputs are taken after (1.2 s).
inline constexpr int kSnapshotCycles = 12;

/// The stage inputs of benchWorlds()[world_index] after kSnapshotCycles closed-loop cycles from
/// its start, built once and cached.
[[nodiscard]] const StageInputs& stageInputs(size_t world_index);

/// The passable cell reachable from `start` (8-connected, no corner cutting) nearest `toward`.
[[nodiscard]] core::Cell nearestReachable(const core::OccupancyGrid& grid, core::Cell start,
                                          const core::Vec2& toward);

}  // namespace colav::bench
