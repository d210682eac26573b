#pragma once

#include <array>
#include <limits>
#include <span>

#include "colav/core/footprint_check.hpp"
#include "colav/core/safety_filter.hpp"
#include "colav/core/types.hpp"

namespace colav::core {

/// The least clearance between the robot's footprint resting at `pose` and the movers, from
/// time `from_s` (seconds from now) to `to_s` or the end of their prediction, whichever comes
/// first (a disc stays where it is predicted to be at its horizon, so later times add
/// nothing): sampled every `step_s` and at both ends. Infinite with no mover.
[[nodiscard]] double restingClearance(const Footprint& footprint, const Pose2& pose,
                                      double from_s, std::span<const MovingDisc> movers,
                                      double step_s = 0.05,
                                      double to_s = std::numeric_limits<double>::infinity());

/// One way out of a moving obstacle's way, as judged by Evasion.
struct EvasionOption {
  Command command;
  double score = 0.0;     ///< the least clearance over its motion and the rest after it (m)
  double to_goal_m = 0.0;  ///< from where it comes to rest to the goal
};

/// Keeping out of a moving obstacle's way (docs/algorithm.md §4.2). A robot that brakes and
/// waits in a walker's predicted way is walked into: when the command the planner chose leaves
/// the robot at rest (after its braking stop) where a predicted disc will reach it, Evasion
/// looks for a command that steps aside or backs off instead. Each candidate, a straight or
/// turning drive forwards (backwards only where the laser sees), is held for a while and
/// braked from in the exact footprint sweep against the hits and the movers at the same moment;
/// its score is the least clearance over that motion and over the rest after it until the
/// prediction's horizon. The best (farthest from every predicted way, then nearest the goal)
/// replaces the chosen command when it leaves clearly more room, and only if the command itself
/// passes the safety filter's one-cycle check as every command does: it never asks for a speed
/// the robot cannot brake from before a hit or a disc. No mover, nothing changes (nothing is
/// computed). Allocates nothing once warm; throws nothing.
class Evasion {
 public:
  /// Whether the robot at rest after `chosen`'s sweep is in a predicted way (the clearance left
  /// then below `need_m`).
  [[nodiscard]] static bool threatened(const SafetyInput& in, const SweepResult& chosen,
                                       double need_m);
  /// A way out better than `chosen` (by at least `gain_m`), into `*out` with its sweep; false
  /// when there is none or no threat. `goal` breaks ties towards it.
  bool evade(const SafetyInput& in, SafetyFilter& filter, const Vec2& goal,
             const SafetyVerdict& chosen, SafetyVerdict* out);
  /// The score of holding `command` for `hold_s` then braking (for tests and views).
  [[nodiscard]] EvasionOption judge(const SafetyInput& in, const Command& command, double hold_s,
                                    const Vec2& goal);

  /// How long a candidate is held in its judgement (s), and the clearance that counts as out
  /// of the way (m), and how much more room an option must leave than the chosen command.
  static constexpr double kHoldS = 1.0;
  static constexpr double kNeedM = 0.15;
  static constexpr double kGainM = 0.05;
  static constexpr int kMaxTried = 6;  ///< options proved by exact sweeps, best first

 private:
  /// The exact footprint sweep of `c` held for `hold_s`, against the hits (and the movers).
  SweepResult sweep(const SafetyInput& in, const Command& c, double hold_s, bool with_movers);
  /// Whether `c`'s one-cycle sweep comes no nearer to each mover, disc by disc, than
  /// `braking`'s, nor, to a disc already within the margin, nearer than now.
  bool perDiscNoNearer(const SafetyInput& in, const Command& c, const Command& braking);

  static constexpr size_t kMaxOptions = 32;

  FootprintChecker checker_;
  std::array<EvasionOption, kMaxOptions> options_;
};

}  // namespace colav::core
