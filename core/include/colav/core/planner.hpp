#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "colav/core/escape.hpp"
#include "colav/core/evasion.hpp"
#include "colav/core/footprint_check.hpp"
#include "colav/core/grid_astar.hpp"
#include "colav/core/jump_point_search.hpp"
#include "colav/core/grid_builder.hpp"
#include "colav/core/hit_memory.hpp"
#include "colav/core/motion_search.hpp"
#include "colav/core/occupancy_grid.hpp"
#include "colav/core/params.hpp"
#include "colav/core/path_tools.hpp"
#include "colav/core/progress_watch.hpp"
#include "colav/core/safety_filter.hpp"
#include "colav/core/tracker.hpp"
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
  int moving_tracks = 0;  ///< tracked obstacles that move: their predicted way is in the grid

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
  bool evading = false;   ///< the command steps out of a moving obstacle's way (§4.2)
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

/// The path selector's rules (docs/algorithm.md §7.3), pure for tests. The bare-ellipse retry
/// is wanted when A* on the full grid did not reach the aim, or only by a detour longer than
/// 1.25 times the straight estimate plus 1 m.
[[nodiscard]] bool wantsNarrowRetry(bool reached, double total_m, double straight_m);
/// The longest first path that needs no retry: 1.25 times the straight estimate plus 1 m.
[[nodiscard]] double narrowRetryAbove(double straight_m);
/// The retry's path is taken when it reaches the aim and the first did not, or when it is more
/// than 1 m shorter.
[[nodiscard]] bool narrowPathBetter(bool narrow_reached, double narrow_total_m, bool reached,
                                    double total_m);
/// A path to the reachable cell nearest an unreachable `goal` is driven only when its end is
/// nearer the goal than the robot by max(2 cells, l1 / 2) (§7.2).
[[nodiscard]] bool partialPathWorthDriving(const Params& params, const Vec2& robot,
                                           const Vec2& goal, const Vec2& path_end);

/// The laser-based collision avoidance of docs/algorithm.md, one cycle per scan. Deterministic:
/// the same inputs in the same order give the same commands (searches are bounded by node
/// counts, never by the clock). Once warm, a cycle allocates nothing.
class Planner {
 public:
  explicit Planner(const Params& params = {});

  /// Replaces the parameters from the next cycle on; rejects invalid ones (nothing changes).
  Status setParams(const Params& params);
  [[nodiscard]] const Params& params() const { return params_; }
  /// Names the parameters in force: a new value (unique in the process) when a cycle starts with
  /// parameters other than the cycle before's (a setParams with the same values changes nothing):
  /// a recording writes the set only when it changes, without comparing the whole Params every
  /// cycle.
  [[nodiscard]] std::uint64_t paramsVersion() const { return params_version_; }
  /// Forgets the path, the remembered hits and the time.
  void reset();
  /// Starts the dead-end watch afresh from the next cycle: time the robot was held still by a
  /// person (an emergency stop, a pause) is no lack of progress. A dead end already declared
  /// stands.
  void restartProgressWatch() { progress_.restart(); }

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
  /// One A* search on a grid, from the robot's cell to the aim.
  struct PathQuery {
    OccupancyGrid* grid = nullptr;
    Cell robot_cell;
    Vec2 robot = Vec2::Zero();
    Vec2 aim = Vec2::Zero();
    bool aim_in_grid = false;  ///< the aim is the target itself, in the grid
    /// A way of a longer total would not be taken: the search may give up beyond it.
    double max_total_m = std::numeric_limits<double>::infinity();
    JumpPointSearch* astar = nullptr;
    bool resume = false;  ///< go on with astar's last search, which gave up, to max_total_m
  };
  struct PathSearch {
    bool found = false;    ///< a path of at least two points
    bool reached = false;  ///< it ends at the aim
    bool gave_up = false;  ///< no way within max_total_m, yet the search can be resumed
    double total_m = 0.0;
    int expansions = 0;    ///< the search's, over all its resumptions
  };
  /// What the path selector decided.
  struct PathChoice {
    bool have_path = false;
    bool narrow = false;  ///< planned on the bare-ellipse grid
  };

  const StepResult& fail(std::string message);
  void applyPendingParams();
  void clearDiagnostics(double stamp);
  void integrateScan(double stamp, const LaserScan& scan, const Pose2& pose);
  void buildGrid(OccupancyGrid& grid, const Inflation& inflation, const Pose2& pose,
                 const Vec2& travel_dir, double speed, std::vector<EllipseInfo>* ellipses,
                 Cell* robot_cell);
  void markExits(OccupancyGrid& grid, Cell start);
  [[nodiscard]] bool relocateTarget(const OccupancyGrid& grid, Vec2& target) const;
  /// A* for `q` into `path` (odometry frame: the robot first, the exact aim last when reached).
  PathSearch planPath(const PathQuery& q, std::vector<Vec2>& path);
  /// The path of §7: the previous one while it holds (on the bare grid in a narrow passage),
  /// else A*, with the narrow-passage retry. Leaves the grid planned on, the path and the
  /// verdicts in the diagnostics.
  PathChoice selectPath(double stamp, const Pose2& pose, const Vec2& travel, const Vec2& aim,
                        bool aim_in_grid);
  Command driveCommand(const OccupancyGrid& grid, const Pose2& pose, const Velocity& vel,
                       bool final_goal, bool narrow);
  Command alignCommand(const Pose2& pose, const Velocity& vel, double alpha);
  /// What the safety filter checks against now: this cycle's hits, the command in flight.
  [[nodiscard]] SafetyInput safetyInput(const Pose2& pose, const Velocity& vel) const;
  SafetyVerdict escapeNow(const SafetyInput& in);
  [[nodiscard]] bool seen(double angle_robot) const;
  /// Whether this scan's beam towards `target` reached it (no obstacle in front of it).
  [[nodiscard]] bool targetVisible(const Pose2& pose, const Vec2& target) const;

  Params params_;
  Params pending_;
  bool params_dirty_ = false;
  std::uint64_t params_version_ = 0;

  StepResult result_;
  OccupancyGrid narrow_grid_;
  HitMemory memory_;
  std::vector<Hit> grid_hits_;  // the memory's hits of the last `memory` s, unless all are
  bool grid_hits_all_ = true;   // all the memory's hits are (the grid draws memory_.hits())
  JumpPointSearch astar_;
  JumpPointSearch narrow_astar_;  // the retry's, so that both searches can go on by turns
  RotationSearch rotation_;
  TranslationSearch translation_;
  SafetyFilter safety_;
  SweptTrack track_;  // the free space the robot came through (wedge_guard.hpp)
  Evasion evasion_;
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
  ProgressWatch progress_;
  Tracker tracker_;
  std::vector<MovingDisc> movers_;  // the moving tracks of this cycle, predicted
};

}  // namespace colav::core
