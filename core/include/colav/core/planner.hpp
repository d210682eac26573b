#pragma once

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

#include "colav/core/escape.hpp"
#include "colav/core/footprint_check.hpp"
#include "colav/core/grid_astar.hpp"
#include "colav/core/grid_builder.hpp"
#include "colav/core/hit_memory.hpp"
#include "colav/core/motion_search.hpp"
#include "colav/core/occupancy_grid.hpp"
#include "colav/core/params.hpp"
#include "colav/core/path_tools.hpp"
#include "colav/core/triangle.hpp"
#include "colav/core/types.hpp"

namespace colav::core {

/// What the planner decided this cycle.
enum class Outcome {
  kDriving,        ///< following a path (or turning to the goal's heading)
  kReached,        ///< at the goal, at rest
  kNarrowPassage,  ///< only the bare-ellipse search found a path: driven at escape speeds
  kEscaping,       ///< boxed in: creeping out towards the most room
  kNoPath,         ///< no way to the target (and not boxed in), or a dead end: standing still
  kBadInput,       ///< the input was unusable: zero command, see `message`
};
[[nodiscard]] std::string_view toString(Outcome outcome);

/// Wall-clock time each stage took, in microseconds (for display only: no decision uses it).
struct StageTimes {
  double grid_us = 0;
  double search_us = 0;
  double smooth_us = 0;
  double command_us = 0;
  double total_us = 0;
};

/// Everything one cycle computed, for views, logs and tests.
struct Diagnostics {
  double stamp = 0.0;
  OccupancyGrid grid;  ///< the grid the path was planned on
  Cell robot_cell;
  double shift_fraction = 0.0;
  Inflation inflation;
  std::vector<EllipseInfo> ellipses;
  int beams = 0, invalid_beams = 0, blind_beams = 0, hits = 0, remembered_hits = 0;

  Vec2 local_target = Vec2::Zero();
  bool target_in_grid = false;   ///< the local target is the target itself
  bool target_relocated = false; ///< the target lay in an obstacle and was moved out
  bool target_reachable = false; ///< the path reaches the local target
  std::vector<Vec2> raw_path;       ///< A*'s path (or the reused one), odometry frame
  std::vector<Vec2> smoothed_path;  ///< after smoothing, odometry frame
  bool path_reused = false;
  ReuseVerdict reuse = ReuseVerdict::kNoPath;
  int astar_expansions = 0;

  bool has_triangle = false;
  CollisionTriangle triangle;
  std::vector<double> rotation_sequence;     ///< rad/s, one per step
  std::vector<double> translation_sequence;  ///< m/s, one per step
  int rotation_expansions = 0, translation_expansions = 0;

  Command planned;        ///< what the searches chose, before the footprint check
  bool command_replaced = false;
  SweepResult sweep;      ///< the footprint check of the command sent
  EscapeDecision escape;  ///< valid when escaping
  StageTimes times;
};

/// The command and the diagnostics of one cycle.
struct StepResult {
  Command command;
  Outcome outcome = Outcome::kBadInput;
  std::string message;  ///< why, for bad input and other non-driving outcomes
  Diagnostics diagnostics;
};

/// The limits of the acceleration searches for `params`: the robot's, or the escape speeds in a
/// narrow passage; a differential drive's wheel limit also caps the turn rate.
[[nodiscard]] MotionLimits motionLimits(const Params& params, bool narrow = false);

/// The laser-based collision avoidance of docs/algorithm.md, one cycle per scan. Deterministic:
/// the same inputs in the same order give the same commands (searches are bounded by node
/// counts, never by the clock). Once warm, a cycle allocates nothing.
class Planner {
 public:
  explicit Planner(const Params& params = {});

  /// Replaces the parameters from the next cycle on; rejects invalid ones (nothing changes).
  Status setParams(const Params& params);
  [[nodiscard]] const Params& params() const { return params_; }
  /// Forgets the path, the remembered hits and the time.
  void reset();
  /// Starts the dead-end watch afresh from the next cycle: time the robot was held still by a
  /// person (an emergency stop, a pause) is no lack of progress. A dead end already declared
  /// stands.
  void restartProgressWatch() { partial_active_ = false; }

  /// One cycle: the scan taken at `stamp` (seconds, never decreasing), the odometry pose, the
  /// measured velocity (robot frame) and the target (odometry frame). The result stays valid
  /// until the next call.
  const StepResult& step(double stamp, const LaserScan& scan, const Pose2& pose,
                         const Velocity& velocity, const Target& target);

  /// Caps a command from elsewhere (a person's, when teleoperating) by the same braking and
  /// exact footprint checks as the planner's own, against the hits of the last cycle: the first
  /// of the command and slower versions of it (then the turn alone, then the speed alone) that
  /// passes, else zero. Call it after step(), with that cycle's pose and velocity; the result
  /// becomes the command in flight for the next cycle's checks.
  [[nodiscard]] Command limit(const Pose2& pose, const Velocity& velocity, const Command& wanted);

 private:
  const StepResult& fail(std::string message);
  /// What makes the input unusable, or empty when it is fine.
  [[nodiscard]] std::string inputProblem(double stamp, const LaserScan& scan, const Pose2& pose,
                                         const Velocity& vel, const Target& target) const;
  void integrateScan(double stamp, const LaserScan& scan, const Pose2& pose);
  void buildGrid(OccupancyGrid& grid, const Inflation& inflation, const Pose2& pose,
                 const Vec2& travel_dir, double speed, std::vector<EllipseInfo>* ellipses,
                 Cell* robot_cell);
  void markExits(OccupancyGrid& grid, Cell start);
  [[nodiscard]] bool relocateTarget(const OccupancyGrid& grid, Vec2& target) const;
  bool planPath(OccupancyGrid& grid, Cell robot_cell, const Vec2& robot, const Vec2& aim,
                bool aim_in_grid, std::vector<Vec2>& path, bool* reached, int* expansions,
                double* total_m);
  Command driveCommand(const OccupancyGrid& grid, const Pose2& pose, const Velocity& vel,
                       bool final_goal, bool narrow);
  Command alignCommand(const Pose2& pose, const Velocity& vel, double alpha);
  /// Whether a straight creep at `v` (sign: forwards or backwards) can brake in the free band
  /// ahead of it (behind it), as every forward command must.
  [[nodiscard]] bool creepFits(double v) const;
  /// A straight creep (forwards, or backwards where the laser sees) that leaves more room than
  /// the robot has now and passes the checks, into `out`; with `only_when_wedged`, only when the
  /// robot is closer than the margin to something.
  bool creepAway(const Pose2& pose, const Velocity& vel, bool only_when_wedged, Command* out);
  /// Whether `command` passes the exact footprint check (its sweep becomes the diagnostics').
  bool passes(const Pose2& pose, const Velocity& vel, const Command& command);
  Command checked(const Pose2& pose, const Velocity& vel, const Command& wanted,
                  bool* replaced);
  Command escapeNow(const Pose2& pose, const Velocity& vel);
  [[nodiscard]] bool seen(double angle_robot) const;
  /// Whether this scan's beam towards `target` reached it (no obstacle in front of it).
  [[nodiscard]] bool targetVisible(const Pose2& pose, const Vec2& target) const;

  Params params_;
  Params pending_;
  bool params_dirty_ = false;

  StepResult result_;
  OccupancyGrid narrow_grid_;
  HitMemory memory_;
  GridAStar astar_;
  RotationSearch rotation_;
  TranslationSearch translation_;
  FootprintChecker footprint_check_;
  Footprint footprint_;

  LaserScan sanitized_;
  std::vector<Hit> fresh_;
  std::vector<Vec2> points_;        // raw hits of this scan and remembered ones, odometry frame
  std::vector<Vec2> points_robot_;  // the same in the robot frame (escape)
  std::vector<Cell> cells_;
  std::vector<Vec2> path_scratch_;
  std::vector<Vec2> previous_path_;  // P_prev: the last smoothed path, odometry frame
  bool previous_narrow_ = false;     // P_prev came from the bare-ellipse grid
  std::vector<int> bfs_;
  std::vector<Cell> relocation_offsets_;

  struct NarrowRetry {  // the last bare-ellipse retry that did not help
    bool valid = false;
    double stamp = 0.0;
    Vec2 robot = Vec2::Zero();
    Vec2 aim = Vec2::Zero();
  };
  NarrowRetry narrow_failed_;

  bool has_stamp_ = false;
  double last_stamp_ = 0.0;
  Command last_command_;
  int held_cycles_ = 0;
  // Dead-end watch: driving to the cell nearest an unreachable target without progress.
  bool partial_active_ = false;
  double partial_best_dist_ = 0.0;
  double partial_since_ = 0.0;
  Vec2 partial_target_ = Vec2::Zero();
  bool dead_end_ = false;  // declared for dead_end_target_: stand still until it shows itself
  Vec2 dead_end_target_ = Vec2::Zero();
};

}  // namespace colav::core
