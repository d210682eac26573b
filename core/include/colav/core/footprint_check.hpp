#pragma once

#include <span>
#include <vector>

#include "colav/core/geometry.hpp"
#include "colav/core/params.hpp"

namespace colav::core {

/// The motion that follows a command: the robot ramps from its velocity towards the command at
/// its acceleration limits for `hold_s` (one cycle plus latency and watchdog), then brakes to a
/// stop. The exact footprint check sweeps the footprint along all of it.
struct SweepSettings {
  double hold_s = 0.15;
  double acc_v = 2.0;
  double acc_omega = 4.0;
  double max_step_m = 0.02;     ///< travel of the footprint's farthest point per sample near obstacles
  double max_leap_m = 0.25;     ///< ...and at most this far from them
  double margin_m = 0.03;       ///< the clearance to keep (as in sweepPasses)
};

/// Result of sweeping the footprint along a command's motion.
struct SweepResult {
  double clearance_now = 0.0;  ///< at the current pose
  double min_clearance = 0.0;  ///< over the whole motion, less the sampling allowance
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
[[nodiscard]] inline bool sweepPasses(const SweepResult& r, double margin) {
  return r.min_clearance >= std::min(margin, r.clearance_now) - 1e-9;
}

/// The footprint of `params`.
[[nodiscard]] Footprint footprintOf(const Params& params);

}  // namespace colav::core
