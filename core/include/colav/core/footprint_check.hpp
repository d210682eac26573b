#pragma once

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
  double max_step_m = 0.02;     ///< travel of the footprint's farthest point per sample near obstacles
  double max_leap_m = 0.25;     ///< ...and at most this far from them
  double fine_step_m = 0.002;   ///< ...and this close within 2 cm of the clearance to keep
  double margin_m = 0.03;       ///< the clearance to keep (as in sweepPasses)
};

/// Result of sweeping the footprint along a command's motion.
struct SweepResult {
  double clearance_now = 0.0;  ///< at the current pose
  double min_clearance = 0.0;  ///< a lower bound over the whole motion (Lipschitz in the samples)
  double final_clearance = 0.0;  ///< where the robot comes to rest
  Pose2 stop_pose;             ///< where the robot comes to rest
  int samples = 0;
};

/// The exact footprint check. Keeps a buffer between calls: allocates nothing once warm.
class FootprintChecker {
 public:
  /// Sweeps `footprint` from `start` moving at `velocity` through the command and the braking
  /// stop after it, against `points` (raw and remembered hits, odometry frame).
  [[nodiscard]] SweepResult sweep(const Footprint& footprint, const Pose2& start,
                                  const Velocity& velocity, const Command& command,
                                  const SweepSettings& settings, std::span<const Vec2> points);

 private:
  std::vector<Vec2> near_;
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
