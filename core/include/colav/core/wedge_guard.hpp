#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "colav/core/footprint_check.hpp"
#include "colav/core/geometry.hpp"
#include "colav/core/types.hpp"

namespace colav::core {

/// The line-up before a narrow passage (docs/algorithm.md §12.3): how far along `path` (from
/// the robot, index 0) the robot should aim. A way-point is reached straight when the body can
/// drive to it along the segment from `robot`: a strip of the half width plus `margin` on each
/// side, reaching the half length past the way-point (the front, with the centre on it), clear
/// of every hit in `points` (odometry frame). Of the way-points reached straight (from 1 up to
/// the first that is not), the farthest from which the robot can go on: the path's end, a place
/// where it can turn in place freely (no hit within the circumradius plus `margin`), or one
/// where it can turn in place to the next leg and drive that straight. If none, the farthest
/// reached straight; at least 1.
/// A robot aiming through a door from off its axis finds the centre line free and its body not:
/// it jams a corner against the post, or stops in front of it where it can neither turn nor go
/// on. Capped here, it heads for a place in front of the door from which it can, and from there
/// through the door along its axis.
[[nodiscard]] size_t lastStraightReach(std::span<const Vec2> points, const Vec2& robot,
                                       std::span<const Vec2> path, const Footprint& footprint,
                                       double margin);

/// Whether the footprint at `at` can turn in place from heading `from` to `to` (the shorter
/// way) keeping `margin` from every hit in `points`.
[[nodiscard]] bool canTurnInPlace(std::span<const Vec2> points, const Footprint& footprint,
                                  const Vec2& at, double from, double to, double margin);

/// The free space the robot came through: every cell (odometry frame) whose centre its footprint
/// has covered in the last `memory_s` seconds, in a window of fixed size that follows the robot
/// (what falls out of it is forgotten). A robot whose laser does not see behind it may back out
/// where its reversed sweep stays inside this space (docs/algorithm.md §12.4): the robot stood
/// there, so nothing stood there then. Allocates in reset() only.
class SweptTrack {
 public:
  static constexpr double kCell = 0.02;  ///< m: a reversed sweep may leave the track by < a cell
  /// s: a pose later than this after the last (missed cycles, rejected scans), or earlier than
  /// it, or a jump of more than 0.5 m, starts the track afresh: what lies between is unknown.
  static constexpr double kMaxGapS = 0.3;

  /// Empties the track; the window holds `window_m` x `window_m` around the robot.
  void reset(double window_m = 6.0);
  /// Marks the footprint at `pose` (at time `stamp`), and the straight or turning motion since
  /// the last pose marked, as swept.
  void add(const Footprint& footprint, const Pose2& pose, double stamp);
  /// Whether every cell whose centre lies inside the footprint at `pose` was swept at or after
  /// `since` (false for cells outside the window).
  [[nodiscard]] bool covers(const Footprint& footprint, const Pose2& pose, double since) const;
  /// Whether the whole motion of the footprint check's model (the command in flight for the
  /// latency, `command` for the hold, then braking; `settings` as for the check) stays inside
  /// the space swept at or after `since`.
  [[nodiscard]] bool coversSweep(const Footprint& footprint, const Pose2& start,
                                 const Velocity& velocity, const Command& command,
                                 const SweepSettings& settings, double since) const;
  /// Forgets every cell whose centre lies within `radius` of `centre`: the robot has since seen
  /// something there (a hit, a moving obstacle), so its having stood there proves nothing now.
  void clearDisc(const Vec2& centre, double radius);
  /// clearDisc around each of `points` (odometry frame).
  void clearNear(std::span<const Vec2> points, double radius);
  /// Each cycle, before add: forgets the cells near every hit (fresh or remembered) and near
  /// every moving obstacle's disc now and where it is predicted, so that the track never claims
  /// free what the robot has since seen occupied. The cells cleared around a hit reach
  /// kHitClear past it: a footprint all of whose covered cell centres lie farther (sampled a
  /// half cell apart) cannot reach the hit.
  void forgetSeen(std::span<const Vec2> points, std::span<const MovingDisc> movers);
  static constexpr double kHitClear = 3.0 * kCell;
  [[nodiscard]] bool empty() const { return !has_last_; }

 private:
  // Visits the cells whose centres lie inside the footprint at `pose`; `visit(index, x, y)` (x, y
  // in the window) returns false to stop (false when stopped, or when a cell lies outside the
  // window).
  template <class Visit>
  bool forEachCell(const Footprint& footprint, const Pose2& pose, Visit&& visit) const;
  void recenter(const Vec2& robot);
  void mark(const Footprint& footprint, const Pose2& pose, float stamp);

  int size_ = 0;                 // cells per side
  int origin_x_ = 0, origin_y_ = 0;  // absolute cell of the window's corner
  std::vector<float> stamp_;     // when each cell was last swept; -inf: never
  std::vector<float> scratch_;   // for recentring
  // Every cell of window row y outside [span_lo_[y], span_hi_[y]] is unswept: widened by every
  // cell marked, moved with the cells when the window moves. clearDisc visits only the cells
  // inside (most hits lie where the robot never stood).
  std::vector<int> span_lo_, span_hi_;
  double base_ = 0.0;            // stamps are kept relative to the first one added
  Pose2 last_;
  double last_stamp_ = 0.0;
  bool has_last_ = false;
};

}  // namespace colav::core
