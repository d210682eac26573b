#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace colav::core {

using Vec2 = Eigen::Vector2d;

/// A pose in the plane: position in metres, heading in radians.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  [[nodiscard]] Vec2 position() const { return {x, y}; }
  [[nodiscard]] bool finite() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta);
  }
};

/// A velocity in the robot frame: forward `v`, lateral `vy` (omni bases only), turn rate `omega`.
struct Velocity {
  double v = 0.0;      ///< m/s along the heading
  double vy = 0.0;     ///< m/s to the left (zero for a differential drive)
  double omega = 0.0;  ///< rad/s, positive counter-clockwise

  [[nodiscard]] bool finite() const {
    return std::isfinite(v) && std::isfinite(vy) && std::isfinite(omega);
  }
  [[nodiscard]] bool isZero() const { return v == 0.0 && vy == 0.0 && omega == 0.0; }
};

/// The motor command the planner sends: a velocity set-point for the next cycle.
using Command = Velocity;

/// One laser sweep. Angles are in the robot frame, beam i measured `ranges[i]` along `angles[i]`.
struct LaserScan {
  std::vector<double> ranges;  ///< metres; NaN, inf, <= 0 or > max_range are invalid beams
  std::vector<double> angles;  ///< radians in the robot frame, one per range
  double max_range_m = 10.0;
  Pose2 mount;  ///< pose of the laser on the robot

  /// A scan of `beams` beams spread evenly over `fov_rad`, centred on the heading.
  static LaserScan uniform(int beams, double fov_rad, double max_range_m);
  /// The beams with a finite range as points in the frame of `robot` (the robot's pose there):
  /// the mount applied, then each beam's angle and range.
  [[nodiscard]] std::vector<Vec2> hitPoints(const Pose2& robot) const;
};

/// Where the robot should go. `has_heading` asks for a final turn to `pose.theta`.
struct Target {
  Pose2 pose;
  bool has_heading = false;
};

/// Wraps an angle into (-pi, pi].
[[nodiscard]] inline double wrapAngle(double a) {
  // Strictly inside (-pi, pi), the remainder is `a` itself (it is exact, and the quotient
  // rounds to 0): skip the library call. NaN fails both comparisons.
  if (a > -M_PI && a < M_PI) return a;
  if (!std::isfinite(a)) return a;
  a = std::remainder(a, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

}  // namespace colav::core
