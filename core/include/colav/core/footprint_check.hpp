#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "colav/core/geometry.hpp"
#include "colav/core/params.hpp"

namespace colav::core {

/// The motion that follows a command: the command in flight acts for the latency, then the robot
/// ramps towards the new command at its acceleration limits for `hold_s` (one cycle plus the
/// watchdog's time), then brakes to a stop. The exact footprint check sweeps all of it.
struct SweepSettings {
  Command previous;        ///< the command in flight, which acts for `latency_s` first
  double latency_s = 0.0;
  double hold_s = 0.15;
  double acc_v = 2.0;
  double acc_omega = 4.0;
  double max_step_m = 0.02;     ///< farthest footprint point's travel per sample near obstacles
  double max_leap_m = 0.25;     ///< ...and at most this far from them
  double fine_step_m = 0.002;   ///< ...and this close within 2 cm of the clearance to keep
  double margin_m = 0.03;       ///< the clearance to keep (as in sweepPasses)
};

/// An obstacle moving at constant velocity, as the tracker predicts it: a disc at
/// `position + velocity * t` whose radius grows by `growth_mps` a second (the velocity's
/// uncertainty), predicted `horizon_s` ahead; beyond, it stays where it would be then.
struct MovingDisc {
  Vec2 position = Vec2::Zero();  ///< now, odometry frame
  Vec2 velocity = Vec2::Zero();  ///< m/s
  double radius = 0.0;           ///< m, now
  double growth_mps = 0.0;
  double horizon_s = 0.0;
  /// rad/s (counter-clockwise positive): the track's turn rate, for curvedAt only.
  double turn_radps = 0.0;

  [[nodiscard]] Vec2 at(double t) const { return position + velocity * std::min(t, horizon_s); }
  /// Where it will be if it keeps turning at `turn_radps` at its speed (constant turn rate and
  /// velocity); at() when it does not turn.
  [[nodiscard]] Vec2 curvedAt(double t) const {
    const double tau = std::min(t, horizon_s), w = turn_radps;
    if (std::abs(w) < 1e-3) return at(t);
    const double c = std::cos(w * tau), s = std::sin(w * tau);
    // The velocity turning at w, integrated over tau.
    return position + Vec2{s * velocity.x() - (1.0 - c) * velocity.y(),
                           s * velocity.y() + (1.0 - c) * velocity.x()} / w;
  }
  [[nodiscard]] double radiusAt(double t) const {
    return radius + growth_mps * std::min(t, horizon_s);
  }
  /// How fast a point of its edge moves at most, m/s.
  [[nodiscard]] double edgeSpeed() const { return velocity.norm() + growth_mps; }
};

/// Result of sweeping the footprint along a command's motion.
struct SweepResult {
  double clearance_now = 0.0;  ///< at the current pose
  double min_clearance = 0.0;  ///< a lower bound over the whole motion (Lipschitz in the samples)
  double final_clearance = 0.0;  ///< where the robot comes to rest
  Pose2 stop_pose;             ///< where the robot comes to rest
  double stop_time_s = 0.0;    ///< ...and when, from now
  int samples = 0;
};

/// The exact footprint check. Keeps a buffer between calls: allocates nothing once warm.
class FootprintChecker {
 public:
  /// Sweeps `footprint` from `start` moving at `velocity` through the command and the braking
  /// stop after it, against `points` (raw and remembered hits, odometry frame) and, in space
  /// and time, against `movers` where each will be at the same moment.
  [[nodiscard]] SweepResult sweep(const Footprint& footprint, const Pose2& start,
                                  const Velocity& velocity, const Command& command,
                                  const SweepSettings& settings, std::span<const Vec2> points,
                                  std::span<const MovingDisc> movers = {});

  /// From this many samples on, a sweep looks at its points nearest first, and stops where the
  /// rest are too far to matter: the same results, sooner (a test compares it with never).
  void setSortAfter(int samples) { sort_after_ = samples; }

 private:
  int sort_after_ = 8;
  // Files `points` into rings by distance from `center` (ringed_, ring_start_).
  void fileInRings(const Vec2& center, std::span<const Vec2> points, double reach);
  std::vector<Vec2> near_;
  std::vector<Vec2> ringed_;        // near_ by rings of distance from the start, nearest first
  std::vector<double> ringed_from_;  // ...and each one's distance
  std::vector<int> ring_start_, fill_, ring_of_;
  std::vector<double> from_;
  double ring_width_ = 0.0;
};

/// A command passes when the clearance never falls below min(margin, current clearance):
/// standing still always passes, and a robot already closer than the margin may not get closer.
/// Such a robot may still move away: the lower bound between samples then dips below where it
/// stands by up to half a fine step (1 mm), which is allowed when it comes to rest farther away,
/// so the allowance cannot add up over cycles.
[[nodiscard]] inline bool sweepPasses(const SweepResult& r, double margin) {
  const double keep = std::min(margin, r.clearance_now);
  if (r.min_clearance >= keep - 1e-9) return true;
  return r.min_clearance >= keep - 1e-3 && r.final_clearance >= r.clearance_now;
}

/// The footprint of `params`.
[[nodiscard]] Footprint footprintOf(const Params& params);

}  // namespace colav::core
