#pragma once

#include <memory>
#include <vector>

#include "colav/core/geometry.hpp"
#include "colav/core/types.hpp"
#include "colav/sim/scenario.hpp"

namespace colav::sim {

/// A shape where it is at the world's current time.
struct PlacedShape {
  Shape shape;      ///< centre and yaw as placed now
  int obstacle = 0; ///< index into the scenario's obstacles
};

/// The obstacles of a scenario at a simulated time. Bullet's dynamic AABB tree (btDbvt, the tree
/// of its broadphase) finds the shapes near a footprint or a fan of rays, and a ray the shapes
/// that move or appear; a uniform grid of the others finds those near a ray. The distances
/// themselves are computed exactly on circles and boxes, since Bullet's convex ray tests miss
/// corners and hit cylinders millimetres early.
class World {
 public:
  explicit World(std::vector<Obstacle> obstacles);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Places every obstacle where it is at `t_s`: moving ones along their way-points, and those
  /// with `appear_at_s <= t_s` present.
  void setTime(double t_s);
  [[nodiscard]] double time() const;

  /// Distance along the unit vector `dir` from `origin` to the first obstacle surface, or +inf
  /// when there is none within `max_range` (0 when `origin` is inside an obstacle). `hint`, if
  /// given, names the shape a neighbouring ray hit (tried first: faster, same result) and
  /// receives the one this ray hit (-1 for none).
  [[nodiscard]] double castRay(const core::Vec2& origin, const core::Vec2& dir, double max_range,
                               int* hint = nullptr) const;

  /// The ranges of a fan of rays from `origin` at the absolute angles `angles` (ascending, evenly
  /// spread, as a laser's beams): ranges[i] is castRay(origin, {cos a_i, sin a_i}, max_range)
  /// to the bit, found shape by shape rather than ray by ray. Angles not evenly spread, and
  /// worlds with many more shapes in reach than rays, are cast ray by ray.
  void castFan(const core::Vec2& origin, const std::vector<double>& angles, double max_range,
               std::vector<double>& ranges) const;
  /// Smallest distance between the footprint placed at `pose` and a present obstacle, negative
  /// by the depth of the deepest overlap; +inf when no obstacle is within `within` metres.
  [[nodiscard]] double clearance(const core::Footprint& footprint, const core::Pose2& pose,
                                 double within) const;

  /// The obstacles (indices into obstacles()) a present shape of which the footprint at `pose`
  /// touches or overlaps, each once, in index order.
  [[nodiscard]] std::vector<int> touching(const core::Footprint& footprint,
                                          const core::Pose2& pose) const;

  /// Whether obstacle `index` moves at the world's current time: it follows its way-points now,
  /// or it appeared within the last `since_s` seconds (arrived where it stands).
  [[nodiscard]] bool movingNow(int index, double since_s) const;

  /// Whether `point` lies inside a present obstacle.
  [[nodiscard]] bool contains(const core::Vec2& point) const;

  /// The present shapes as placed now (for views and tests).
  [[nodiscard]] std::vector<PlacedShape> presentShapes() const;
  [[nodiscard]] const std::vector<Obstacle>& obstacles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Where an obstacle's anchor is at `t_s` under `motion` (or at rest without one).
[[nodiscard]] core::Vec2 anchorAt(const Obstacle& obstacle, double t_s);

/// The velocity of an obstacle's anchor at `t_s` (zero at rest, before its start, and once it
/// has stopped at the last way-point of a motion that does not loop).
[[nodiscard]] core::Vec2 velocityAt(const Obstacle& obstacle, double t_s);

/// Signed distance between the footprint at `pose` and one shape (negative: overlap depth).
[[nodiscard]] double footprintDistance(const core::Footprint& footprint, const core::Pose2& pose,
                                       const Shape& shape);

/// Exact distance along the unit ray to the shape, or +inf on a miss (0 from inside).
[[nodiscard]] double rayShape(const core::Vec2& origin, const core::Vec2& dir, const Shape& shape);

}  // namespace colav::sim
