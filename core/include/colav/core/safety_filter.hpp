#pragma once

#include <cmath>
#include <span>

#include "colav/core/footprint_check.hpp"
#include "colav/core/geometry.hpp"
#include "colav/core/params.hpp"
#include "colav/core/types.hpp"
#include "colav/core/wedge_guard.hpp"

namespace colav::core {

/// What the safety filter checks a command against: one cycle's robot and hits.
struct SafetyInput {
  const Params* params = nullptr;
  Footprint footprint;
  Pose2 pose;
  Velocity velocity;
  Command in_flight;                   ///< the last command sent: it acts first
  std::span<const Vec2> points;        ///< raw and remembered hits, odometry frame
  std::span<const Vec2> points_robot;  ///< the same in the robot frame
  bool back_seen = false;              ///< the laser sees straight behind the robot
  std::span<const MovingDisc> movers;  ///< tracked moving obstacles, checked in space and time
  /// The free space the robot came through, or none: where the laser does not see behind, a
  /// backward command is allowed when its whole sweep stays inside the part swept at or after
  /// `track_since` (docs/algorithm.md §12.4).
  const SweptTrack* track = nullptr;
  double track_since = 0.0;
  /// Whether the laser sees along a bearing of the robot frame (rad), with `sees_context`; none:
  /// only `back_seen` is known (the front half counts as seen, the back half as `back_seen`).
  bool (*sees)(const void* context, double bearing) = nullptr;
  const void* sees_context = nullptr;
  bool narrow = false;  ///< in a narrow passage (the planner drives at escape_v there)

  [[nodiscard]] bool seesBearing(double bearing) const {
    if (sees != nullptr) return sees(sees_context, bearing);
    return std::abs(wrapAngle(bearing)) < M_PI_2 || back_seen;
  }
};

/// The command the filter lets through, and the footprint sweep that proves it.
struct SafetyVerdict {
  Command command;
  bool replaced = false;  ///< not the command wanted
  SweepResult sweep;      ///< the sweep of `command`
};

/// The sweep settings of a command judged in `in`: held `hold_s` (the filter holds a command for
/// the reaction time; evasion's candidates for longer), then braked at the planner's limits, after
/// the command in flight, with the margin to keep.
[[nodiscard]] SweepSettings sweepSettings(const SafetyInput& in, double hold_s);

/// The safety filter of docs/algorithm.md §12: the exact footprint sweep of a command and its
/// braking stop against the hits, and the slower, turn-only, straight or creeping replacements
/// when it fails. No side effects beyond its own scratch buffers: the same input gives the same
/// verdict. Allocates nothing once warm.
class SafetyFilter {
 public:
  /// Whether `command` passes the exact footprint check (standing still always does); its sweep
  /// into `*sweep` either way.
  bool passes(const SafetyInput& in, const Command& command, SweepResult* sweep);
  /// Whether a straight creep at `v` (sign: forwards or backwards) can brake in the free band
  /// ahead of it (behind it), as every forward command must.
  [[nodiscard]] bool creepFits(const SafetyInput& in, double v) const;
  /// Whether `command` may back up: the laser sees behind, or the whole motion of the footprint
  /// check's model stays inside the remembered swept track. True for a command that does not.
  [[nodiscard]] static bool backAllowed(const SafetyInput& in, const Command& command);
  /// A straight creep at escape_v (forwards, or backwards where the laser sees) that leaves more
  /// room than the robot has now and passes, into `*out` with its sweep; with
  /// `only_when_wedged`, only when the robot is closer than the margin to something.
  bool creepAway(const SafetyInput& in, bool only_when_wedged, SafetyVerdict* out);
  /// The planner's commands: `wanted` if it passes, else the first that passes of two thirds and
  /// one third of its speed with its turn, the turn alone, the speed alone; a differential
  /// robot's turn on the spot that fails, a creep while turning or a straight creep away; else
  /// zero.
  [[nodiscard]] SafetyVerdict check(const SafetyInput& in, const Command& wanted);
  /// A person's command (already clamped to the limits): it, two thirds and one third of its
  /// speed with its turn, the turn alone, the speed alone, a third of the speed alone: the
  /// first that passes into `*out`, or false (and zero, with `replaced` and no sweep).
  bool limit(const SafetyInput& in, const Command& wanted, SafetyVerdict* out);

 private:
  FootprintChecker checker_;
};

}  // namespace colav::core
