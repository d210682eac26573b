#pragma once

#include <optional>

#include "colav/core/types.hpp"

namespace colav::core {

/// Distance along the unit ray `dir` from `origin` to the circle, if it hits (0 from inside).
[[nodiscard]] std::optional<double> rayCircle(const Vec2& origin, const Vec2& dir,
                                              const Vec2& center, double radius);
/// Distance along the unit ray to the segment ab, if it hits.
[[nodiscard]] std::optional<double> raySegment(const Vec2& origin, const Vec2& dir, const Vec2& a,
                                               const Vec2& b);
/// Distance along the unit ray to a box of half extents `half` centred at `center`, turned by
/// `yaw`, if it hits (0 from inside).
[[nodiscard]] std::optional<double> rayBox(const Vec2& origin, const Vec2& dir, const Vec2& center,
                                           double yaw, const Vec2& half);

/// The robot's shape: a rectangle centred on its origin, or a circle.
struct Footprint {
  double half_length = 0.254;  ///< along the heading
  double half_width = 0.215;   ///< across the heading
  double radius = 0.0;         ///< > 0 makes it a circle

  [[nodiscard]] bool isCircle() const { return radius > 0.0; }
  /// Radius of the smallest circle around the origin that holds the footprint.
  [[nodiscard]] double circumradius() const;
  /// Signed distance from the footprint placed at `pose` to `point`: negative inside.
  [[nodiscard]] double distanceTo(const Pose2& pose, const Vec2& point) const;
};

/// Pose after driving at constant (v, vy, omega) for `t` seconds from `start` (exact arc).
[[nodiscard]] Pose2 integrate(const Pose2& start, const Velocity& vel, double t);

}  // namespace colav::core
